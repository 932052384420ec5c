// Joins closed segments (streams that each start with a keyframe, spec.md
// 3.10) into one stream, so a long sequence can be encoded as parallel jobs.
// Keyframe and block-list payloads are copied untouched; only the ids and
// frame indices that number records are renumbered.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mm::bs {

// Each segment must be a valid stream; all must share frame size, pixel
// format, colour description and frame rate. The result's frame f of segment
// s is frame (frames of segments before s) + f. Ancillary chunks are dropped.
// On failure returns false with the problem in `error` and the segment it is
// in (0-based; kNoSegment when it is the whole) in `failed_segment`; `out` is
// then unspecified.
inline constexpr std::size_t kNoSegment = ~std::size_t{0};
bool concatenate_streams(const std::vector<std::span<const std::uint8_t>>& segments,
                         std::vector<std::uint8_t>& out, std::string& error, std::size_t& failed_segment);

}  // namespace mm::bs
