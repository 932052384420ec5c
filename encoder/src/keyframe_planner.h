// Where keyframes go (issue 7, --keyint auto): a keyframe only where the
// in-between frames would otherwise fall below the quality target. From each
// keyframe the planner tries ever longer arcs (doubling, then bisecting) and
// keeps the longest whose worst in-between still meets the target; a camera
// that stops moving for the rest of the sequence needs no further keyframe.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "mm/enc/arc_encoder.h"
#include "mm/enc/sequence_encoder.h"

namespace mm::enc {

struct KeyframePlan {
  std::vector<std::size_t> keys;
  std::vector<ArcEncoding> arcs;  // arcs[i] joins keys[i] and keys[i + 1]
  // Frames after the last keyframe that simply show it (a still tail).
  bool still_tail = false;
  std::size_t arcs_tried = 0;
};

// Fixed spacing: keyframes every `keyint` frames and at the last frame.
KeyframePlan plan_fixed(const FrameSource& source, const SequenceSettings& settings);

// Adaptive: settings.psnr_target and settings.max_keyint bound the arcs.
KeyframePlan plan_adaptive(const FrameSource& source, const SequenceSettings& settings,
                           const std::function<void(std::size_t)>& progress = {});

}  // namespace mm::enc
