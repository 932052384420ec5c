// A keyframe's geometry (GEOM chunk, spec.md 4.8): one quadtree of planar
// blocks over the node's image, coded once and shared by every face that uses
// the node as a source (motion_model 2). Each block carries a disparity plane
// (its value at the block's anchor and x/y gradients); the frame's projective
// params then say where every pixel of the block goes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mm/bitstream/syntax.h"

namespace mm::bs {

// Gradients are in 2^-8 disparity steps per pixel: a plane across a 256 px
// block then rounds to within half a step at its far edge.
inline constexpr int kGradientFracBits = 8;
inline constexpr std::int32_t kMaxGradient = 1 << 24;
// Blocks smaller than 4 x 4 code no gradients: at that size a plane's tilt
// moves a pixel by less than the disparity rounding does.
inline constexpr int kGradientMinLog2 = 2;
inline constexpr std::int32_t kMaxDisparity = 65535;
inline constexpr int kMaxPrecisionShift = 15;

// Residuals are coded in steps of 2^precision_shift disparity units, and a
// block's gradient residuals in steps that tilt its plane by one such step
// across half its width: coarser for larger blocks' neighbours' sake, and
// never finer than the disparity itself is coded.
inline int gradient_shift(int precision_shift, int size_log2) {
  const int s = precision_shift + kGradientFracBits - (size_log2 - 1);
  return s < 0 ? 0 : s;
}

struct NodeGeometry {
  std::uint32_t node_id = 0;
  std::uint8_t max_block_log2 = 6;
  std::uint8_t precision_shift = 0;
  // Source 0 blocks; read_geometry() returns them in drawing order (4.7:
  // disparity ascending, then coding order). `parallax` equals `disparity`.
  std::vector<Block> blocks;
};

// The block's anchor, the centre of its pixels clipped to the image, in
// 1/16 px (as for motion_model 1).
inline std::int64_t block_anchor_x(const Block& b, std::uint32_t width) {
  const std::int64_t x1 = std::min<std::int64_t>(std::int64_t(b.x) + (std::int64_t(1) << b.size_log2), width);
  return (std::int64_t(b.x) + x1) * 8;
}
inline std::int64_t block_anchor_y(const Block& b, std::uint32_t height) {
  const std::int64_t y1 =
      std::min<std::int64_t>(std::int64_t(b.y) + (std::int64_t(1) << b.size_log2), height);
  return (std::int64_t(b.y) + y1) * 8;
}

// The plane of a block whose anchor is (ax, ay), evaluated at (x, y), all in
// 1/16 px; rounded half up and clamped to [0, kMaxDisparity].
inline std::int32_t plane_disparity(std::int32_t disparity, std::int32_t gx, std::int32_t gy, std::int64_t ax,
                                    std::int64_t ay, std::int64_t x, std::int64_t y) {
  constexpr int shift = kGradientFracBits + 4;
  const std::int64_t v =
      disparity + ((gx * (x - ax) + gy * (y - ay) + (std::int64_t(1) << (shift - 1))) >> shift);
  return std::int32_t(v < 0 ? 0 : (v > kMaxDisparity ? kMaxDisparity : v));
}

// The GEOM payload for `geometry`, whose blocks must be disjoint quadtree
// nodes of a width x height image below max_block_log2 (any order). Each
// plane is coded to the nearest value the precision allows; `decoded`, if
// given, receives the geometry as a decoder reads it back.
std::vector<std::uint8_t> write_geometry(const NodeGeometry& geometry, std::uint32_t width,
                                         std::uint32_t height, NodeGeometry* decoded = nullptr);

// Parses a GEOM payload; `node_count` bounds its node_id.
bool read_geometry(const std::uint8_t* data, std::size_t size, std::uint32_t width, std::uint32_t height,
                   std::uint32_t node_count, NodeGeometry& geometry, std::string& error);

}  // namespace mm::bs
