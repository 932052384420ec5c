// Bitstream 2.0's geometry for a planned sequence: one GEOM per keyframe
// (node_geometry_encoder.h), and every arc rewritten as a planar face
// (motion_model 2) that draws its two nodes' geometry with per-frame
// projective params in one sequence-wide disparity unit.
#pragma once

#include <functional>
#include <vector>

#include "keyframe_planner.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/encoder/sequence_encoder.h"

namespace mm::enc {

// The geometry of each of plan.keys (node_id = its index); plan.arcs'
// faces and params become planar, except still arcs and arcs whose params
// do not fit the syntax, which keep their own.
std::vector<bs::NodeGeometry> planarise_plan(const FrameSource& source, const SequenceSettings& settings,
                                             KeyframePlan& plan,
                                             const std::function<void(std::size_t)>& done = {});

// Which geometry planarise_plan fits at keyframe quality `quality` (it
// coarsens as the quality falls, with frame residuals): equal classes give
// equal geometry, so a quality search fits each class once.
int geometry_class(const SequenceSettings& settings, int quality);

}  // namespace mm::enc
