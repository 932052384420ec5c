// Fixed-point units shared by the encoder, the decoder and spec.md (section 5).
#pragma once

#include <cstdint>

namespace mm::bs {

// Offsets and trajectory coefficients are in 1/16 px. Rounding to 1/16 px
// moves a point by at most 1/32 px, under a tenth of the sub-pixel accuracy a
// bilinear resampler can show, and each extra bit would cost about one bit
// per coefficient per block.
inline constexpr int kOffsetFracBits = 4;
inline constexpr std::int32_t kOffsetOne = 1 << kOffsetFracBits;

// The interpolation parameter t is T / 65536 with T in [0, 65536].
inline constexpr int kTFracBits = 16;
inline constexpr std::uint32_t kTOne = 1u << kTFracBits;

// Blending weights are in 1/256.
inline constexpr int kWeightBits = 8;
inline constexpr std::uint32_t kWeightOne = 1u << kWeightBits;

// Largest |coefficient| the syntax allows: 2^20 / 16 = 65536 px.
inline constexpr std::int32_t kMaxCoefficient = 1 << 20;

// Displacement in 1/16 px of a trajectory c1*s + c2*s^2 at s = S / 65536,
// rounded half up. All intermediates fit in 64 bits for |c| <= kMaxCoefficient.
inline constexpr std::int32_t trajectory_displacement(std::int32_t c1, std::int32_t c2, std::uint32_t s) {
  const std::int64_t s64 = s;
  const std::int64_t s_squared = (s64 * s64 + (std::int64_t(1) << 15)) >> kTFracBits;
  return std::int32_t((std::int64_t(c1) * s64 + std::int64_t(c2) * s_squared + (std::int64_t(1) << 15)) >>
                      kTFracBits);
}

// --- The projective motion model (motion_model 1, spec.md 5.1.2). A block
// whose anchor is at a (pixels) with parallax P moves to proj(M a + P e):
// exact reprojection of the anchor for a camera the frame describes by M (the
// rotation homography) and e (the epipole, scaled by the face's parallax unit).
struct ProjectiveParams {
  std::int64_t m[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // row-major, units 2^-28
  std::int64_t e[3] = {0, 0, 0};
};

inline constexpr int kProjectiveFracBits = 28;
// Bounds that keep every intermediate below 2^62 (spec.md 7.2).
inline constexpr std::int64_t kMaxProjectiveLinear = std::int64_t(1) << 34;  // m0 m1 m3 m4 m6 m7
inline constexpr std::int64_t kMaxProjectiveShift = std::int64_t(1) << 44;   // m2 m5 m8
inline constexpr std::int64_t kMaxProjectiveEpipole = std::int64_t(1) << 40;
inline constexpr std::int32_t kMaxDisplacement = 1 << 30;  // 1/16 px

inline constexpr bool projective_params_valid(const ProjectiveParams& p) {
  for (int i = 0; i < 9; ++i) {
    const std::int64_t limit = (i % 3 == 2) ? kMaxProjectiveShift : kMaxProjectiveLinear;
    if (p.m[i] < -limit || p.m[i] > limit) return false;
  }
  for (int i = 0; i < 3; ++i)
    if (p.e[i] < -kMaxProjectiveEpipole || p.e[i] > kMaxProjectiveEpipole) return false;
  return true;
}

inline constexpr ProjectiveParams identity_projective() {
  ProjectiveParams p;
  p.m[0] = p.m[4] = p.m[8] = std::int64_t(1) << kProjectiveFracBits;
  return p;
}

// floor(n / d) for d > 0.
inline constexpr std::int64_t floor_div(std::int64_t n, std::int64_t d) {
  const std::int64_t q = n / d;
  return (n % d != 0 && n < 0) ? q - 1 : q;
}

// Displacement in 1/16 px of an anchor at (ax, ay) (1/16 px) with parallax
// `parallax`; false when the anchor falls behind the camera.
inline constexpr bool projective_displacement(const ProjectiveParams& p, std::int64_t ax, std::int64_t ay,
                                              std::uint32_t parallax, std::int32_t& dx, std::int32_t& dy) {
  std::int64_t q[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    q[i] =
        p.m[3 * i] * ax + p.m[3 * i + 1] * ay + p.m[3 * i + 2] * kOffsetOne + p.e[i] * std::int64_t(parallax);
  if (q[2] <= 0) return false;
  // Rounded half up to 1/16 px: floor((2 * 16 * q + q2) / (2 * q2)).
  const std::int64_t x = floor_div(2 * kOffsetOne * q[0] + q[2], 2 * q[2]);
  const std::int64_t y = floor_div(2 * kOffsetOne * q[1] + q[2], 2 * q[2]);
  const std::int64_t lim = kMaxDisplacement;
  dx = std::int32_t(x - ax < -lim ? -lim : (x - ax > lim ? lim : x - ax));
  dy = std::int32_t(y - ay < -lim ? -lim : (y - ay > lim ? lim : y - ay));
  return true;
}

// The parameters of a view between coded frames, blended from those at the
// face's nodes with weights (65536 - t - t2, t, t2) / 65536: for an arc
// (t2 = 0) the view at t between its two nodes. Each entry rounded half up.
inline constexpr ProjectiveParams blend_projective(const ProjectiveParams& at0, const ProjectiveParams& at1,
                                                   const ProjectiveParams& at2, std::uint32_t t,
                                                   std::uint32_t t2) {
  ProjectiveParams out;
  const std::int64_t w1 = t, w2 = t2, w0 = std::int64_t(kTOne) - t - t2,
                     half = std::int64_t(1) << (kTFracBits - 1);
  for (int i = 0; i < 9; ++i) out.m[i] = (w0 * at0.m[i] + w1 * at1.m[i] + w2 * at2.m[i] + half) >> kTFracBits;
  for (int i = 0; i < 3; ++i) out.e[i] = (w0 * at0.e[i] + w1 * at1.e[i] + w2 * at2.e[i] + half) >> kTFracBits;
  return out;
}

}  // namespace mm::bs
