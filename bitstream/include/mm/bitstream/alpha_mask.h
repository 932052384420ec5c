// The alpha mask of a keyframe in a stream with alpha (spec.md 5.8.1): one
// bit per pixel, 1 where the pixel is part of the object, rows of
// ceil(width / 8) bytes, most significant bit first, as one Zstandard frame.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mm::bs {

// `mask`: width * height values, nonzero = part of the object.
std::vector<std::uint8_t> encode_alpha_mask(const std::vector<std::uint8_t>& mask, int width, int height,
                                            int zstd_level = 19);

// Decodes into `mask` (width * height values, 255 = object, 0 = not); false
// with a message when the bytes are not such a frame.
bool decode_alpha_mask(const std::uint8_t* data, std::size_t size, int width, int height,
                       std::vector<std::uint8_t>& mask, std::string& error);

}  // namespace mm::bs
