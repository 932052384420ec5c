// Where keyframes go. Every keyframe left out is a frame synthesised instead
// of stored, so --keyint auto places one only where the in-between frames
// would otherwise fall below the quality target (--keyint rd: where a
// keyframe costs less per frame than a longer arc; --keyint N: every N
// frames). From each keyframe the planner tries ever longer arcs (doubling,
// then bisecting) and keeps the longest whose worst in-between still meets
// the target; a camera that stops moving for the rest of the sequence needs
// no further keyframe.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "mm/encoder/arc_encoder.h"
#include "mm/encoder/sequence_encoder.h"

namespace mm::enc {

struct KeyframePlan {
  std::vector<std::size_t> keys;
  std::vector<ArcEncoding> arcs;  // arcs[i] joins keys[i] and keys[i + 1]
  // Frames after the last keyframe that simply show it (a still tail).
  bool still_tail = false;
  std::size_t arcs_tried = 0;
};

// Keyframes at `keys` (increasing, from 0 to the last frame), e.g. every
// keyint frames (keyframe_positions).
KeyframePlan plan_listed(const FrameSource& source, const SequenceSettings& settings,
                         const std::vector<std::size_t>& keys);

// The price of bits against squared error, and what a keyframe costs.
struct KeyframePrice {
  double lambda = 1.0;      // squared error (R, G, B summed) per bit
  double bits_per_px = 12;  // a keyframe's
  double sse_per_px = 0;    // a keyframe's remaining error
};

// By rate and distortion (--keyint rd): from each keyframe, the arc length
// (1, 2, 4, ... up to max_keyint) with the lowest cost per frame, where cost
// is the next keyframe's bits, the block list's bits and the in-betweens'
// squared error divided by lambda.
KeyframePlan plan_rate_distortion(const FrameSource& source, const SequenceSettings& settings,
                                  const KeyframePrice& price,
                                  const std::function<void(std::size_t)>& progress = {});

// Adaptive: settings.psnr_target and settings.max_keyint bound the arcs.
KeyframePlan plan_adaptive(const FrameSource& source, const SequenceSettings& settings,
                           const std::function<void(std::size_t)>& progress = {});

}  // namespace mm::enc
