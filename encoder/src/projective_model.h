// The encoder's side of motion_model 1: the real-valued rotation homography
// and epipole that take a source camera's pixels to a target camera, and
// their fixed-point form (bitstream/fixed_point.h, spec.md 5.1.2).
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "mm/bitstream/fixed_point.h"
#include "mm/common/camera.h"

namespace mm::enc {

// Target pixel (homogeneous) = M (u, v, 1) + disparity * e, where disparity
// is 1 / planar depth in the source camera.
struct ProjectiveReal {
  glm::dmat3 m{1.0};
  glm::dvec3 e{0.0};
};

ProjectiveReal projective_between(const Camera& source, const Camera& target);

// `unit`: the disparity one parallax step stands for. False if a value falls
// outside the syntax's bounds.
bool quantise_projective(const ProjectiveReal& p, double unit, bs::ProjectiveParams& out);

// The disparity one parallax step stands for, given the blocks' disparities:
// robust to a few extreme blocks (a pixel a millimetre from the lens), which
// saturate at the top step instead of coarsening every other block's parallax.
double parallax_unit(std::vector<double> disparities);

// The real-valued displacement of an anchor at (u, v) px with disparity d;
// false behind the camera.
bool projective_displacement_real(const ProjectiveReal& p, double u, double v, double d, glm::dvec2& out);

}  // namespace mm::enc
