#include "trajectory_fit.h"

#include <algorithm>
#include <cmath>

namespace mm::enc {

std::vector<double> fit_frame_parameters(const PixelTracks& a, const PixelTracks& b) {
  const int frames = a.targets - 1;
  std::vector<double> t(std::size_t(std::max(frames, 0)));
  const std::size_t na = std::size_t(a.width) * std::size_t(a.height);
  const std::size_t nb = std::size_t(b.width) * std::size_t(b.height);
  for (int k = 0; k < frames; ++k) {
    // Minimise sum_A |d_k - t D|^2 + sum_B |d'_k - (1 - t) D'|^2 over t.
    double num = 0, den = 0;
    for (std::size_t i = 0; i < na; ++i) {
      if (!a.valid[i]) continue;
      const glm::dvec2 d(a.at(k, i)), full(a.at(frames, i));
      num += glm::dot(d, full);
      den += glm::dot(full, full);
    }
    for (std::size_t i = 0; i < nb; ++i) {
      if (!b.valid[i]) continue;
      const glm::dvec2 d(b.at(k, i)), full(b.at(frames, i));
      num += glm::dot(full, full) - glm::dot(d, full);
      den += glm::dot(full, full);
    }
    // Nothing moves: any t explains it; keep the frames evenly spaced.
    const double even = double(k + 1) / double(frames + 1);
    t[std::size_t(k)] = den > 1e-12 ? std::clamp(num / den, 0.0, 1.0) : even;
  }
  return t;
}

namespace {

double max_error(std::span<const double> s, std::span<const glm::dvec2> m, const Trajectory& f) {
  double e = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const glm::dvec2 p = f.linear * s[k] + f.quadratic * (s[k] * s[k]);
    e = std::max(e, glm::length(p - m[k]));
  }
  return e;
}

}  // namespace

Trajectory fit_trajectory(std::span<const double> s, std::span<const glm::dvec2> m, bool allow_quadratic,
                          double quadratic_tolerance) {
  Trajectory lin;
  double ss = 0;
  glm::dvec2 sm(0);
  for (std::size_t k = 0; k < s.size(); ++k) {
    ss += s[k] * s[k];
    sm += s[k] * m[k];
  }
  if (ss > 0) lin.linear = sm / ss;
  lin.max_error = max_error(s, m, lin);
  if (!allow_quadratic || lin.max_error <= quadratic_tolerance || s.size() < 2) return lin;

  // Normal equations for [s, s^2], shared by both axes.
  double s3 = 0, s4 = 0;
  glm::dvec2 s2m(0);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double q = s[k] * s[k];
    s3 += q * s[k];
    s4 += q * q;
    s2m += q * m[k];
  }
  const double det = ss * s4 - s3 * s3;
  if (std::abs(det) < 1e-12 * std::max(1.0, ss * s4)) return lin;
  Trajectory quad;
  quad.has_quadratic = true;
  quad.linear = (sm * s4 - s2m * s3) / det;
  quad.quadratic = (s2m * ss - sm * s3) / det;
  quad.max_error = max_error(s, m, quad);
  // Worth its bits only if it brings the block noticeably closer.
  return quad.max_error + 1.0 / 32 < lin.max_error ? quad : lin;
}

}  // namespace mm::enc
