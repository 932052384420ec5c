// Predicted keyframes (spec.md 5.6.3, version 2.2): keyframe_codec 2 codes a
// keyframe as a residual against an earlier node's keyframe drawn to this
// node's camera through that node's geometry. A renderer's next keyframe is
// mostly the previous one seen from a little further on, so the residual
// costs a fraction of an intra picture.
//
// This is the payload's syntax only; the prediction is core's
// (mm/core/predicted_keyframe.h) and the checks against the rest of the
// stream (the reference exists, precedes the node, has geometry; the chain
// is at most kMaxPredictionDepth long) are the decoder's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mm/bitstream/fixed_point.h"

namespace mm::bs {

inline constexpr std::uint8_t kKeyframePredicted = 2;
inline constexpr std::size_t kPredictedHeaderSize = 101;  // ref_node_id, ref_params, residual_codec
inline constexpr int kMaxPredictionDepth = 64;
// The lowest version_minor of a version 2 stream with predicted keyframes.
inline constexpr std::uint8_t kVersionMinorPredictedKeyframes = 2;

struct PredictedKeyframe {
  std::uint32_t ref_node_id = 0;
  ProjectiveParams ref_params;      // the reference's pixels to this node's camera
  std::uint8_t residual_codec = 1;  // 0 lossless (taken mod 256), 1 AV1 (offset by 128)
  // The residual image's payload: a view into the parsed bytes.
  const std::uint8_t* residual = nullptr;
  std::size_t residual_size = 0;
};

// Parses a keyframe_codec 2 payload and checks what it holds alone, in
// spec.md's order: the fixed part is there, ref_params are within the
// bounds of 3.6.1, residual_codec is 0 or 1. Errors start with
// "predicted keyframe: ".
bool read_predicted_keyframe(const std::uint8_t* payload, std::size_t size, PredictedKeyframe& out,
                             std::string& error);

// The payload of a predicted keyframe whose residual is `residual`, coded by
// keyframe codec `residual_codec`.
std::vector<std::uint8_t> write_predicted_keyframe(std::uint32_t ref_node_id,
                                                   const ProjectiveParams& ref_params,
                                                   std::uint8_t residual_codec,
                                                   const std::vector<std::uint8_t>& residual);

}  // namespace mm::bs
