// The conformance checksum of decoded pictures (spec.md 5.5) and of a whole
// stream, on the public C API: what `mmdec --md5` prints, what
// conformance/md5/*.md5 hold, and what the conformance tests compare.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "mmdec/mmdec.h"

namespace mm::analysis {

// The MD5 of a picture's visible area: rows top to bottom, R, G, B (and A for
// RGBA32 pictures, a stream with alpha) per pixel, the stride's padding
// excluded.
std::string picture_md5(const MmdecPicture& p);

// One line of an MD5 file: "<md5>  <frame>\n".
std::string md5_line(const std::string& md5, std::uint32_t frame);

// Opens the stream data[0, size) with `settings` and hands every frame, in
// order, to `frame` (the picture is valid during the call). On the first
// error it stops and returns the decoder's message (mmdec_last_error, or the
// error's name when no context opened); empty when every frame decoded.
std::string for_each_frame(const std::uint8_t* data, std::size_t size, const MmdecSettings& settings,
                           const std::function<void(std::uint32_t index, const MmdecPicture&)>& frame);

// Decodes every frame of the stream data[0, size) in order with `threads`
// decoder threads (0: automatic), alpha kept (RGBA32 pictures for a stream
// with alpha), and returns the frames' md5_line()s. On the first error it
// stops: `error` is the decoder's message (mmdec_last_error) and the lines
// are those of the frames before. `error` is empty when all frames decoded.
std::string stream_md5_lines(const std::uint8_t* data, std::size_t size, int threads, std::string& error);

}  // namespace mm::analysis
