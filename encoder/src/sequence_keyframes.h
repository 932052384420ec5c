// The keyframes of a planned sequence, coded as the stream will carry them:
// intra, or predicted from the previous node (spec.md 5.6.3), with their
// alpha masks for a sprite.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "keyframe_planner.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/encoder/sequence_encoder.h"

namespace mm::enc {

// The keyframe exchange rate between squared error and bits, measured on
// the first keyframe when the sequence has not measured it already.
double keyframe_lambda(const FrameSource& source, const KeyframeSettings& settings, double measured);

// Every keyframe of the plan, coded with `settings` (with `alpha`, each with
// its alpha mask): intra, or predicted from the one before through its
// geometry (spec.md 5.6.3) where that costs less, with an intra keyframe at
// least every `intra_every` (bounding what a seek decodes). Sets each
// keyframe's squared error in `frame_sse`, and the keyframe counts of `stats`.
std::vector<EncodedKeyframe> code_keyframes(const FrameSource& source, const KeyframePlan& plan,
                                            const std::vector<bs::NodeGeometry>& geometry,
                                            const KeyframeSettings& settings,
                                            const SequenceSettings& sequence, double lambda,
                                            SequenceStats& stats, std::vector<double>& frame_sse,
                                            const std::function<void(std::size_t)>& done = {});

}  // namespace mm::enc
