// motion_model 2 (spec.md 5.1.5): a block of a node's geometry moves with the
// motion its disparity plane induces in the view. Five points of the block
// (its anchor and the middles of its four edges) are reprojected exactly; the
// affine map through them is inverted once per block, and every destination
// pixel is then drawn backward from the source position that map gives, so a
// magnified block has no cracks inside it and a rotated one keeps its shape.
#pragma once

#include <cstdint>

#include "mm/bitstream/fixed_point.h"
#include "mm/bitstream/syntax.h"
#include "mm/common/image.h"
#include "mm/core/block_mover.h"
#include "mm/core/canvas.h"

namespace mm::core {

// Largest stretch of a block along either axis, and largest shrink: beyond
// them a block is not drawn (it is seen nearly edge-on, or the camera is
// inside it).
inline constexpr std::int64_t kMaxStretch = 16;
inline constexpr std::int64_t kMaxSourceStep = std::int64_t(1) << 20;  // |U| bound, 2^-16 (16 px per px)
// Source positions of the backward map are in 2^-20 px (1/16 px, 2^16 finer).
inline constexpr int kSourcePositionBits = 20;

// The block's forward map as the decoder computes it, all in 1/16 px: the
// anchor (ax, ay) lands at (p0x, p0y); the edge middles at +-half_x along x
// land at p0 +- (ax_span / 2, ...): (span_xx, span_xy) is the image of the
// block's full width, (span_yx, span_yy) of its full height.
struct PlanarWarp {
  std::int64_t anchor_x = 0, anchor_y = 0;
  std::int64_t half_x = 0, half_y = 0;  // half the clipped block size
  std::int64_t p0x = 0, p0y = 0;
  std::int64_t span_xx = 0, span_xy = 0, span_yx = 0, span_yy = 0;
  std::int64_t det = 0;  // span_xx * span_yy - span_yx * span_xy > 0
  // Target disparity labels at the five points, in 2^-8 label steps.
  std::int64_t label_anchor = 0, label_dx = 0, label_dy = 0;  // dx: at +half_x minus at -half_x
};

// False when the block is not drawn: a point behind the camera or far out of
// range, a fold (det <= 0) or a stretch beyond kMaxStretch.
bool planar_warp(const bs::Block& b, int width, int height, const bs::ProjectiveParams& params,
                 PlanarWarp& warp);

// The block placed for drawing (PlacedBlock::planar); false when it is not
// drawn or lands outside the width x height frame.
bool place_planar(const bs::Block& b, int src_width, int src_height, const bs::ProjectiveParams& params,
                  bool bilinear, int width, int height, PlacedBlock& placed);

// Rows [y_lo, y_hi) of a placed planar block into its source's layer.
void draw_warped(const PlacedBlock& placed, int y_lo, int y_hi, const RgbImage& src,
                 const LayerPointers& layer);

// The kernels of draw_warped, per run of a row: n >= 1 pixels whose source
// positions (2^-20 px) are (sx, sy) + k (dx, dy), k < n, all inside the
// source image. They write exactly the 3 n bytes at `o` (the bytes around
// belong to other blocks). Vector versions give exactly the bytes of the
// portable ones (cpu_features.h; tests/simd_kernels_test.cpp).
using PlanarRowFn = void (*)(std::uint8_t* o, std::int64_t sx, std::int64_t sy, std::int64_t dx,
                             std::int64_t dy, int n, const RgbImage& src);
// n labels Clip3(0, 65535, (label + k step) >> 24).
using PlanarLabelsFn = void (*)(std::uint16_t* out, std::int64_t label, std::int64_t step, int n);
struct PlanarKernels {
  PlanarRowFn nearest_row;   // the pixel containing each position
  PlanarRowFn bilinear_row;  // planar_bilinear of spec.md 5.1.5
  PlanarLabelsFn labels;
};

// (S - 2^19) >> 16: a source position, 2^-20 px, minus half a pixel, in 1/16 px.
inline std::int64_t planar_bilinear_t(std::int64_t s) {
  return (s - (std::int64_t(1) << 19)) >> 16;
}
// True when every bilinear sample of the run has its four neighbours inside
// the image, with a row below the lower ones (so loads of up to 8 bytes from
// the upper-left neighbour stay inside the image).
bool planar_row_interior(std::int64_t sx, std::int64_t sy, std::int64_t dx, std::int64_t dy, int n,
                         const RgbImage& src);

void planar_nearest_row_scalar(std::uint8_t* o, std::int64_t sx, std::int64_t sy, std::int64_t dx,
                               std::int64_t dy, int n, const RgbImage& src);
void planar_bilinear_row_scalar(std::uint8_t* o, std::int64_t sx, std::int64_t sy, std::int64_t dx,
                                std::int64_t dy, int n, const RgbImage& src);
void planar_labels_scalar(std::uint16_t* out, std::int64_t label, std::int64_t step, int n);
const PlanarKernels& planar_kernels_scalar();
#if defined(__x86_64__) || defined(__i386__)
#define MM_HAVE_PLANAR_SSE41 1
const PlanarKernels& planar_kernels_sse41();  // call only where cpu_flags() has kCpuSse41
// The SSE4.1 set with an AVX2 bilinear kernel; only where both are there.
const PlanarKernels& planar_kernels_avx2();
bool planar_cpu_has_avx2();
#endif
// The fastest set this machine runs.
const PlanarKernels& planar_kernels_for_cpu();

}  // namespace mm::core
