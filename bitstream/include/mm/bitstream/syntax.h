// The decoded form of the stream's syntax elements (spec.md section 3). The
// names match spec.md so the two can be read side by side.
#pragma once

#include <cstdint>
#include <vector>

namespace mm::bs {

// One quadtree block of a source keyframe: the pixels [x, x + size) x
// [y, y + size) (clipped to the image) moving as one along its trajectory.
struct Block {
  std::uint16_t x = 0;
  std::uint16_t y = 0;
  std::uint8_t size_log2 = 0;  // block side 1 << size_log2
  std::uint8_t source = 0;     // index into the face's sources
  bool has_quadratic = false;
  std::int32_t linear_x = 0, linear_y = 0;        // c1, 1/16 px
  std::int32_t quadratic_x = 0, quadratic_y = 0;  // c2, 1/16 px; zero unless has_quadratic
  // Relative disparity (0 = infinitely far, 65535 = the face's nearest), used
  // to blend samples of one surface and to prefer the background when filling.
  std::uint16_t disparity = 0;
};

// A face between 2 (an arc) or 3 source keyframes: every source's blocks in
// one list, in drawing order (back to front).
struct Face {
  std::uint8_t source_count = 2;
  std::vector<Block> blocks;
};

}  // namespace mm::bs
