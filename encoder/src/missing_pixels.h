// The pixels of a frame that was not rendered which morphing cannot make
// (paper 2.3.2, 4.5: "render only those missing pixels"), judged on the
// synthesis the decoder will show.
#pragma once

#include <vector>

#include "keyframe_planner.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/core/synthesize.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/encoder/sequence_encoder.h"

namespace mm::enc {

// From a two-source synthesis still held in `scratch`: holes (neither
// source's blocks reached the pixel; the fill guessed) and pixels both
// sources cover that differ by more than `levels` in some channel (shading
// that depends on the view, or a surface one source places wrongly). A face
// without blocks (copied) has neither.
MissingPixels missing_pixels(const core::SynthesisStats& stats, const core::SynthesisScratch& scratch,
                             int levels);

// Calls settings.on_missing_pixels for each in-between of the coded plan
// that was not rendered, adding (where the source has the frame's depth) the
// surfaces neither keyframe of its arc sees; sums them in stats.missing_pixels.
void report_missing_pixels(const FrameSource& source, const SequenceSettings& settings,
                           const KeyframePlan& plan, const std::vector<EncodedKeyframe>& coded,
                           const std::vector<bs::NodeGeometry>& geometry, SequenceStats& stats);

}  // namespace mm::enc
