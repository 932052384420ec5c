#include "projective_model.h"

#include <algorithm>
#include <cmath>

namespace mm::enc {
namespace {

// Pixel (u, v, 1) times planar depth z from an OpenGL camera-space point:
// u = cx + fx x / -z, v = cy - fy y / -z.
glm::dmat3 pixel_from_camera(const Intrinsics& k) {
  // GLM is column-major: columns are (fx, 0, 0), (0, -fy, 0), (-cx, -cy, -1).
  return glm::dmat3(glm::dvec3(k.fx, 0, 0), glm::dvec3(0, -k.fy, 0), glm::dvec3(-k.cx, -k.cy, -1));
}

}  // namespace

ProjectiveReal projective_between(const Camera& source, const Camera& target) {
  const glm::dmat3 rs(source.cam_to_world), rt(target.cam_to_world);
  const glm::dvec3 cs(source.cam_to_world[3]), ct(target.cam_to_world[3]);
  const glm::dmat3 kt = pixel_from_camera(target.k);
  ProjectiveReal p;
  p.m = kt * glm::transpose(rt) * rs * glm::inverse(pixel_from_camera(source.k));
  p.e = kt * glm::transpose(rt) * (cs - ct);
  return p;
}

bool quantise_projective(const ProjectiveReal& p, double unit, bs::ProjectiveParams& out) {
  const double scale = std::ldexp(1.0, bs::kProjectiveFracBits);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const double v = std::round(p.m[c][r] * scale);
      const double limit = double(c == 2 ? bs::kMaxProjectiveShift : bs::kMaxProjectiveLinear);
      if (!(std::abs(v) <= limit)) return false;
      out.m[r * 3 + c] = std::int64_t(v);
    }
    // P * e with P in parallax steps: e scaled by the unit, and by 16 for the
    // 1/16 px anchor coordinates the M columns multiply.
    const double v = std::round(p.e[r] * unit * scale * bs::kOffsetOne);
    if (!(std::abs(v) <= double(bs::kMaxProjectiveEpipole))) return false;
    out.e[r] = std::int64_t(v);
  }
  return true;
}

double parallax_unit(std::vector<double> disparities) {
  if (disparities.empty()) return 1.0;
  std::sort(disparities.begin(), disparities.end());
  const double max = disparities.back();
  const double p999 = disparities[std::size_t(0.999 * double(disparities.size() - 1))];
  const double top = p999 > 0 ? std::min(max, 2.0 * p999) : max;
  return top > 0 ? top / 65535.0 : 1.0;
}

bool projective_displacement_real(const ProjectiveReal& p, double u, double v, double d, glm::dvec2& out) {
  const glm::dvec3 q = p.m * glm::dvec3(u, v, 1.0) + d * p.e;
  if (!(q.z > 0)) return false;
  out = glm::dvec2(q.x / q.z - u, q.y / q.z - v);
  return true;
}

}  // namespace mm::enc
