#include "frame_param_coder.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mm::enc {
namespace {

int shift_below(double step) {
  if (!(step >= 1.0)) return 0;
  return std::clamp(int(std::floor(std::log2(step))), 0, bs::kMaxParamShift);
}

}  // namespace

std::array<std::uint8_t, 3> param_shifts_for(const bs::ProjectiveParams& p, int width, int height) {
  // q = M (16u, 16v, 16) + P e over the image's corners and the parallax
  // range; q[2] is affine in (u, v, P), so its least value is at a corner.
  double q2_min = std::numeric_limits<double>::infinity(), extent = 0;
  for (double u : {0.0, double(width)})
    for (double v : {0.0, double(height)})
      for (double parallax : {0.0, 65535.0}) {
        double q[3];
        for (int r = 0; r < 3; ++r)
          q[r] = 16.0 * (double(p.m[3 * r]) * u + double(p.m[3 * r + 1]) * v + double(p.m[3 * r + 2])) +
                 parallax * double(p.e[r]);
        q2_min = std::min(q2_min, q[2]);
        if (q[2] > 0) extent = std::max({extent, std::abs(q[0] / q[2]), std::abs(q[1] / q[2])});
      }
  if (!(q2_min > 0)) return {0, 0, 0};
  // A coefficient off by half a step moves x = q0 / q2 by at most
  // (dq0 + |x| dq2) / q2: a third of the error for each class.
  const double budget = 2.0 * kParamErrorPx / 3.0 * q2_min / (1.0 + extent);
  return {std::uint8_t(shift_below(budget / (16.0 * double(width + height)))),
          std::uint8_t(shift_below(budget / 16.0)), std::uint8_t(shift_below(budget / 65535.0))};
}

FrameParamCoder::FrameParamCoder(const bs::Face& face, int width, int height)
    : state_(bs::face_param_state(face)), width_(width), height_(height) {}

std::array<std::uint8_t, 3> FrameParamCoder::code(std::uint32_t t, std::uint32_t t2,
                                                  std::vector<bs::ProjectiveParams>& params) {
  std::array<std::uint8_t, 3> shifts{bs::kMaxParamShift, bs::kMaxParamShift, bs::kMaxParamShift};
  if (!state_.usable || params.size() != std::size_t(state_.source_count) || std::uint64_t(t) + t2 > 65536u)
    return {0, 0, 0};
  for (const bs::ProjectiveParams& p : params) {
    const std::array<std::uint8_t, 3> s = param_shifts_for(p, width_, height_);
    for (int k = 0; k < 3; ++k) shifts[std::size_t(k)] = std::min(shifts[std::size_t(k)], s[std::size_t(k)]);
  }
  bs::ProjectiveParams coded[3];
  bs::quantise_frame_params(state_, t, t2, params.data(), shifts, coded);
  std::copy(coded, coded + params.size(), params.begin());
  bs::record_frame_params(state_, t, t2, params.data());
  return shifts;
}

}  // namespace mm::enc
