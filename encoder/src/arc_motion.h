// The block motion of an arc's face (spec.md 5.1.2): trajectories in t
// (motion_model 0, the paper) or exact reprojection of each block
// (motion_model 1, projective), whichever the settings ask for or, in auto,
// whichever puts the candidate blocks closer to their exact positions.
#pragma once

#include <array>
#include <vector>

#include "arc_candidates.h"
#include "mm/bitstream/syntax.h"

namespace mm::enc {

struct ArcMotion {
  int model = 0;
  double parallax_unit = 0;  // the disparity one parallax step stands for
  // model 1: per in-between frame, each source's projective params; and each
  // source seen from each keyframe.
  std::vector<std::vector<bs::ProjectiveParams>> frames;
  std::array<std::array<bs::ProjectiveParams, 2>, 2> endpoints{};
  // Mean over the candidates of each model's largest miss, px (projective: 0
  // where the model is not possible).
  double mean_error_px[2] = {0, 0};
};

// `motion_setting` is ArcSettings::motion_model. Sets each candidate's
// projective_error where the projective model is possible (it is not when a
// camera is too far for the syntax's bounds).
ArcMotion choose_arc_motion(const Camera& a, const Camera& b, const std::vector<Camera>& inbetween,
                            std::vector<ArcCandidate>& candidates, int width, int height, int motion_setting);

}  // namespace mm::enc
