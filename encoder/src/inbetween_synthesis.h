// Every in-between of a coded plan, synthesised as a decoder will show it:
// from the decoded keyframes (predicted ones included) through each arc's
// face. The encoder judges corrections and missing pixels on this.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "keyframe_planner.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/core/synthesize.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/encoder/sequence_encoder.h"

namespace mm::enc {

// Called per in-between in frame order with the synthesis (which the visitor
// may change, e.g. by a patch), its stats, and the scratch whose canvas
// still holds each source's layer.
using InbetweenVisitor =
    std::function<void(std::size_t frame, RgbImage& synthesised, const core::SynthesisStats& stats,
                       const core::SynthesisScratch& scratch)>;

void synthesize_inbetweens(const FrameSource& source, const SequenceSettings& settings,
                           const KeyframePlan& plan, const std::vector<EncodedKeyframe>& coded,
                           const std::vector<bs::NodeGeometry>& geometry, const InbetweenVisitor& visit);

// Whether frame `f`'s colour was rendered.
inline bool is_rendered(const FrameSource& source, std::size_t f) {
  return !source.rendered || source.rendered(f);
}

}  // namespace mm::enc
