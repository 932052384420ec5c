// The encoder's side of hole patches (spec.md 5.7; the decoder's side is
// mm/core/hole_patch_decoder.h): which pixels of an in-between to send where
// morphing fails, as tiles where the decoder's synthesis and hole fill miss
// the true frame by more than the tile costs. Costs and gains are weighed with one exchange rate, lambda
// (squared error saved per bit), measured from the keyframe codec's own
// operating point so that a sent tile buys quality at least as cheaply as
// keyframe bits would.
#pragma once

#include <optional>

#include "mm/bitstream/syntax.h"
#include "mm/common/image.h"
#include "mm/encoder/keyframe_encoder.h"

namespace mm::enc {

struct HolePatchPrice {
  double lambda = 1.0;          // squared error (summed over R, G, B) saved per bit
  double coded_sse_per_px = 0;  // what a coded pixel still misses by
  double bits_per_px = 12;      // what a coded pixel costs
};

// lambda from coding `keyframe` at the settings' quality and 10 steps away
// (AV1); for lossless keyframes, whose error is 0, lambda = 1 and the cost is
// the measured bits per pixel. `lambda_scale` multiplies lambda.
HolePatchPrice measure_hole_patch_price(const RgbImage& keyframe, const KeyframeSettings& settings,
                                        double lambda_scale);

struct HolePatchDecision {
  std::size_t candidates = 0;  // tiles the estimate proposed
  double sse_before = 0, sse_after = 0;
  std::size_t bits = 0;
};

// The patch worth sending for a frame whose decoded synthesis is `decoded`
// and whose render is `truth`, or nothing. With `holes` (one byte per pixel,
// nonzero where no block arrived and the fill guessed), only tiles with a
// hole are considered; without it, every tile is.
std::optional<bs::HolePatch> choose_hole_patch(std::uint32_t frame_index, const RgbImage& decoded,
                                               const RgbImage& truth, const std::uint8_t* holes,
                                               const KeyframeSettings& settings, const HolePatchPrice& price,
                                               int tile_log2, HolePatchDecision& decision);

}  // namespace mm::enc
