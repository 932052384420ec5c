#include "arc_motion.h"

#include <algorithm>
#include <cmath>

#include "projective_model.h"

namespace mm::enc {
namespace {

// The projective model of an arc: every in-between camera seen from each
// source, real-valued and in fixed point, and each source seen from each
// keyframe. `ok` is false if a value falls outside the syntax's bounds.
struct ArcProjective {
  bool ok = true;
  std::vector<std::array<ProjectiveReal, 2>> real;
  std::vector<std::vector<bs::ProjectiveParams>> fixed;
  std::array<std::array<bs::ProjectiveParams, 2>, 2> endpoints{};
};

ArcProjective arc_projective(const Camera& a, const Camera& b, const std::vector<Camera>& inbetween,
                             double unit) {
  const std::size_t frames = inbetween.size();
  ArcProjective p;
  p.real.resize(frames);
  p.fixed.assign(frames, std::vector<bs::ProjectiveParams>(2));
  const Camera* keyframes[2] = {&a, &b};
  for (std::size_t k = 0; k < frames; ++k)
    for (std::size_t src = 0; src < 2; ++src) {
      p.real[k][src] = projective_between(*keyframes[src], inbetween[k]);
      p.ok &= quantise_projective(p.real[k][src], unit, p.fixed[k][src]);
    }
  for (std::size_t src = 0; src < 2; ++src)
    for (std::size_t end = 0; end < 2; ++end)
      p.ok &= quantise_projective(projective_between(*keyframes[src], *keyframes[end]), unit,
                                  p.endpoints[src][end]);
  return p;
}

// The largest distance, over the in-between frames, between where the
// projective model puts the block's centre (at its quantised parallax) and
// its mean exact displacement; 1e9 if it falls behind a camera.
double projective_error(const ArcCandidate& c, const ArcProjective& p, double unit, int width, int height) {
  const int size = 1 << c.quad.size_log2;
  const double u = 0.5 * (c.quad.x + std::min(c.quad.x + size, width));
  const double v = 0.5 * (c.quad.y + std::min(c.quad.y + size, height));
  const double d = std::round(c.quad.disparity / unit) * unit;
  double error = 0;
  for (std::size_t k = 0; k < p.real.size(); ++k) {
    glm::dvec2 disp;
    if (!projective_displacement_real(p.real[k][std::size_t(c.source)], u, v, d, disp)) return 1e9;
    error = std::max(error, glm::length(disp - c.quad.mean[k]));
  }
  return error;
}

double parallax_unit_of(const std::vector<ArcCandidate>& candidates) {
  std::vector<double> disparities;
  disparities.reserve(candidates.size());
  for (const ArcCandidate& c : candidates) disparities.push_back(c.quad.disparity);
  return parallax_unit(std::move(disparities));
}

}  // namespace

ArcMotion choose_arc_motion(const Camera& a, const Camera& b, const std::vector<Camera>& inbetween,
                            std::vector<ArcCandidate>& candidates, int width, int height,
                            int motion_setting) {
  ArcMotion motion;
  motion.parallax_unit = parallax_unit_of(candidates);
  ArcProjective projective;
  projective.ok = motion_setting != 0;
  if (projective.ok) projective = arc_projective(a, b, inbetween, motion.parallax_unit);

  double error_sum[2] = {0, 0};
  for (const ArcCandidate& c : candidates) error_sum[0] += c.fit.max_error;
  if (projective.ok)
    for (ArcCandidate& c : candidates) {
      c.projective_error = projective_error(c, projective, motion.parallax_unit, width, height);
      error_sum[1] += c.projective_error;
    }
  const double n_candidates = std::max<double>(1.0, double(candidates.size()));
  motion.mean_error_px[0] = error_sum[0] / n_candidates;
  motion.mean_error_px[1] = projective.ok ? error_sum[1] / n_candidates : 0.0;

  if (projective.ok && (motion_setting == 1 || error_sum[1] < error_sum[0])) {
    motion.model = 1;
    motion.frames = std::move(projective.fixed);
    motion.endpoints = projective.endpoints;
  }
  return motion;
}

}  // namespace mm::enc
