// Writes a planned, coded sequence as a stream (spec.md 3): each node with
// its frame record and geometry, then each arc's face and in-between frames
// with their hole patches and residuals; counts the bytes of each part.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "keyframe_planner.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/bitstream/syntax.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/encoder/sequence_encoder.h"

namespace mm::enc {

// What an in-between gets beyond its synthesis: sent pixels, a residual.
struct FrameCorrections {
  std::optional<bs::HolePatch> patch;
  std::optional<bs::FrameResidual> residual;
  bool sent = false;  // the residual carries pixels rendered after encoding
};
using Corrections = std::vector<FrameCorrections>;  // by frame; may be empty

// The stream of a planned sequence with its keyframes coded; fills the size
// figures of `stats`.
std::vector<std::uint8_t> write_stream(const FrameSource& source, const SequenceSettings& settings,
                                       const KeyframePlan& plan, const std::vector<EncodedKeyframe>& coded,
                                       const std::vector<bs::NodeGeometry>& geometry, SequenceStats& stats,
                                       const Corrections& corrections = {});

}  // namespace mm::enc
