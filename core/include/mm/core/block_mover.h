// Moves a face's blocks to their positions at the frame's parameters and
// draws their pixels into the canvas, in list order (spec.md 5.1-5.3).
#pragma once

#include <cstdint>
#include <span>

#include "mm/bitstream/syntax.h"
#include "mm/common/image.h"
#include "mm/core/canvas.h"
#include "mm/core/frame_params.h"

namespace mm::core {

enum class Resampling {
  nearest,   // each block lands on whole pixels, as in the paper
  bilinear,  // each pixel is resampled at the block's 1/16 px position
};

// The displacement (1/16 px) the decoder gives block `b` of a source of
// width x height; false if the block is not drawn (behind the camera).
bool block_displacement(const bs::Block& b, int width, int height, std::uint8_t motion_model,
                        const SourceParams& params, std::int32_t& dx, std::int32_t& dy);

// motion_model 2: destination pixel (x0 + i, y0 + j) samples its source at
// (sx, sy) + i * step_x + j * step_y, in 2^-20 px, if that lies inside the
// block's source rectangle; its label is label >> 24 (clamped to 16 bits),
// affine the same way.
struct PlanarPlacement {
  std::int64_t sx = 0, sy = 0, sx_step_x = 0, sy_step_x = 0, sx_step_y = 0, sy_step_y = 0;
  std::int64_t label = 0, label_step_x = 0, label_step_y = 0;
  std::int64_t src_x0 = 0, src_y0 = 0, src_x1 = 0, src_y1 = 0;  // 2^-20 px
};

// A block where it lands at a frame's parameters: its destination, clipped to
// the frame and never empty, and how its pixels are sampled.
struct PlacedBlock {
  std::int32_t x0, y0, x1, y1;  // destination rectangle [x0, x1) x [y0, y1)
  std::int32_t dx, dy;          // whole-pixel displacement: dest (x, y) reads source (x - dx, y - dy)
  std::int8_t ex, ey;           // the rest, 1/16 px, in [-8, 7]
  std::uint8_t source;
  bool bilinear;  // resampled (bilinear mode and a fractional rest)
  std::uint16_t label;
  bool warped = false;  // motion_model 2: drawn backward through `planar`
  PlanarPlacement planar;
};

// False when block `b` (of `src`) is not drawn: behind the camera, or landing
// outside the width x height frame.
bool place_block(const bs::Block& b, const RgbImage& src, std::uint8_t motion_model,
                 const SourceParams& params, Resampling resampling, int width, int height,
                 PlacedBlock& placed);

// Draws rows [y_lo, y_hi) of a placed block (within its rectangle) into
// its source's layer.
void draw_placed(const PlacedBlock& placed, int y_lo, int y_hi, const RgbImage& src,
                 const LayerPointers& layer);

// Draws every block into its source's layer; blocks naming a source outside
// `sources` are skipped (the parser rejects such streams first). With
// `only_source` >= 0, only that source's blocks: each layer depends only on
// its own blocks, so layers can be drawn by different threads.
void move_blocks(const bs::Face& face, std::span<const RgbImage* const> sources, const FrameParams& params,
                 Resampling resampling, Canvas& canvas, int only_source = -1);

}  // namespace mm::core
