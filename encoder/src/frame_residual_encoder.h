// Frame residuals (spec.md 3.7.2, 5.9): an in-between's error against what
// the decoder synthesises, coded like a predicted keyframe's residual and
// sent where it saves more squared error than lambda times its bits. View
// interpolation stops near a ceiling that keyframe quality cannot lift
// (detail a new viewpoint samples differently); a residual lifts it, and
// costs little where the synthesis is already close.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "mm/bitstream/syntax.h"
#include "mm/common/image.h"
#include "mm/encoder/keyframe_encoder.h"

namespace mm::enc {

struct FrameResidualDecision {
  double sse_before = 0, sse_after = 0;
  std::size_t bytes = 0;  // of the residual kept
  int quality = -1;       // the AV1 quality kept; -1: none sent; -2: lossless
};

// The residual of `decoded` (the frame as the decoder makes it) against
// `truth` over the whole frame, coded at a few AV1 qualities at and below
// `settings.quality`; the one with the least squared error plus `lambda`
// times its bits, or none when sending nothing costs less. Lossless settings
// send none (a lossless residual costs about an intra keyframe).
std::optional<bs::FrameResidual> choose_frame_residual(std::uint32_t frame_index, const RgbImage& decoded,
                                                       const RgbImage& truth,
                                                       const KeyframeSettings& settings, double lambda,
                                                       FrameResidualDecision& decision);

// Pixels of a frame that was not rendered, rendered afterwards (`sent` where
// `mask` is nonzero), as a residual over their bounding rectangle: without
// loss (keyframe codec 0: they decode exactly), or by AV1 at the keyframes'
// quality or coarser, or not at all, whichever costs least in squared error
// against them plus `lambda` times the bits (elsewhere the synthesis is all
// that is known, so error counts against it). `exact`: without loss.
std::optional<bs::FrameResidual> choose_sent_pixels(std::uint32_t frame_index, const RgbImage& decoded,
                                                    const RgbImage& sent,
                                                    const std::vector<std::uint8_t>& mask,
                                                    const KeyframeSettings& settings, double lambda,
                                                    bool exact, FrameResidualDecision& decision);

}  // namespace mm::enc
