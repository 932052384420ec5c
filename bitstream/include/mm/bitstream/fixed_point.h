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

}  // namespace mm::bs
