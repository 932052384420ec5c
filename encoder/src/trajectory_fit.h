// Fitting the interpolation parameter of each frame and a polynomial
// trajectory per block (paper 2.2, with the quadratic term only where needed).
#pragma once

#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "mm/encoder/correspondence.h"

namespace mm::enc {

// The t of each in-between frame that best explains both sources' exact
// displacements with linear trajectories, in least squares. Tracks of A end
// with B's camera and tracks of B with A's, each after the in-between frames.
std::vector<double> fit_frame_parameters(const PixelTracks& a, const PixelTracks& b);

struct Trajectory {
  glm::dvec2 linear{0}, quadratic{0};
  bool has_quadratic = false;
  double max_error = 0;  // px, against the samples
};

// Fits displacement(s) = linear * s + quadratic * s^2 to samples (s_k, m_k),
// which include the far keyframe at s = 1.
Trajectory fit_trajectory(std::span<const double> s, std::span<const glm::dvec2> m, bool allow_quadratic,
                          double quadratic_tolerance);

}  // namespace mm::enc
