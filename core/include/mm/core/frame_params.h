// What a frame asks of each source of a face (spec.md 5.1.1): where along
// its trajectories it is, how much its samples weigh, and, for the
// projective model, the camera motion.
#pragma once

#include <cstdint>
#include <vector>

#include "mm/bitstream/syntax.h"

namespace mm::core {

// Per source of a face: where along its trajectories (s, in 1/65536) and how
// much its samples weigh when blended (1/256).
struct SourceParams {
  std::uint32_t s = 0;
  std::uint32_t weight = 0;
  bs::ProjectiveParams projective;  // motion_model 1 only
};

struct FrameParams {
  SourceParams sources[3];
};

// An arc's sources at t = T / 65536: source 0 moves by s = T, source 1 by
// s = 65536 - T; the weights follow t, never reaching 0 so a pixel seen by
// only one source keeps a weight.
FrameParams arc_params(std::uint32_t t);

// The same, with each source's projective params for motion_model 1: the
// frame's own when it carries them, else blended from the face's endpoints.
// Three-source faces weigh their sources (65536 - t - t2, t, t2).
FrameParams face_params(const bs::Face& face, std::uint32_t t, const std::vector<bs::ProjectiveParams>* exact,
                        std::uint32_t t2 = 0);

}  // namespace mm::core
