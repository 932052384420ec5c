// Every vector kernel must give exactly the bytes of its portable version
// (cpu_features.h), on inputs built to reach each branch of the rule: either
// layer or both or neither covered, labels on both sides of the same-surface
// margin, every weight, and lengths that leave every possible tail.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

#include "mm/core/cpu_features.h"
#include "mm/core/merge_two.h"
#include "mm/core/planar_block.h"

namespace {

struct Layers {
  std::vector<std::uint8_t> rgb[2], covered[2];
  std::vector<std::uint16_t> label[2];
};

Layers random_layers(std::size_t n, std::mt19937& rng) {
  Layers l;
  for (int s = 0; s < 2; ++s) {
    l.rgb[s].resize(3 * n);
    l.covered[s].resize(n);
    l.label[s].resize(n);
    for (auto& v : l.rgb[s]) v = std::uint8_t(rng());
    for (auto& v : l.covered[s]) v = std::uint8_t(rng() % 3 != 0);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t base = std::uint16_t(rng() % 3 == 0 ? rng() : rng() % 64);
    // The other label near the margin (hi >> 4) + 16 of it, or anywhere.
    const int margin = (base >> 4) + 16;
    const int offset = rng() % 4 == 0 ? int(rng() % 65536) - base : margin - 2 + int(rng() % 5);
    l.label[0][i] = base;
    l.label[1][i] = std::uint16_t(std::clamp(base + (rng() % 2 ? offset : -offset), 0, 65535));
    if (rng() % 2) std::swap(l.label[0][i], l.label[1][i]);
  }
  return l;
}

#ifdef MM_HAVE_SSE41_KERNELS
TEST(SimdKernels, MergeTwoSse41EqualsScalar) {
  if (!(mm::core::cpu_flags() & mm::core::kCpuSse41)) GTEST_SKIP() << "no SSE4.1 on this machine";
  std::mt19937 rng(77);
  std::size_t blends = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = trial < 100 ? std::size_t(trial) : 100 + rng() % 5000;
    const Layers l = random_layers(n, rng);
    const std::uint32_t wa = 1 + std::uint32_t(rng() % 255), wb = 256 - wa;
    const mm::core::LayerView a{l.rgb[0].data(), l.label[0].data(), l.covered[0].data()};
    const mm::core::LayerView b{l.rgb[1].data(), l.label[1].data(), l.covered[1].data()};
    std::vector<std::uint8_t> rgb_s(3 * n), rgb_v(3 * n), cov_s(n), cov_v(n);
    std::vector<std::uint16_t> lab_s(n), lab_v(n);
    const std::size_t u_s =
        mm::core::merge_two_scalar(a, b, wa, wb, n, rgb_s.data(), cov_s.data(), lab_s.data());
    const std::size_t u_v =
        mm::core::merge_two_sse41(a, b, wa, wb, n, rgb_v.data(), cov_v.data(), lab_v.data());
    ASSERT_EQ(u_s, u_v) << "trial " << trial;
    ASSERT_EQ(rgb_s, rgb_v) << "trial " << trial << ", n " << n << ", wa " << wa;
    ASSERT_EQ(cov_s, cov_v) << "trial " << trial;
    ASSERT_EQ(lab_s, lab_v) << "trial " << trial;
    for (std::size_t i = 0; i < n; ++i)
      blends += l.covered[0][i] && l.covered[1][i] && rgb_s[3 * i] != l.rgb[0][3 * i] &&
                rgb_s[3 * i] != l.rgb[1][3 * i];
  }
  EXPECT_GT(blends, 1000u) << "the inputs must reach the blend";
}
#endif

#ifdef MM_HAVE_PLANAR_SSE41
// Runs of planar_block.h's row kernels: n positions from a start to an end
// inside the image, some at its edges and corners (where bilinear clamps and
// a 4-byte read could pass the image's end), written between guard bytes
// that must stay untouched.
TEST(SimdKernels, PlanarRowsSse41AndAvx2EqualScalar) {
  if (!(mm::core::cpu_flags() & mm::core::kCpuSse41)) GTEST_SKIP() << "no SSE4.1 on this machine";
  std::mt19937 rng(78);
  const mm::core::PlanarKernels& scalar = mm::core::planar_kernels_scalar();
  const mm::core::PlanarKernels& sse41 = mm::core::planar_kernels_sse41();
  const bool avx2 = mm::core::planar_cpu_has_avx2();
  if (!avx2) std::printf("no AVX2 on this machine: the SSE4.1 kernels only\n");
  std::size_t runs = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const int w = 1 + int(rng() % 40), h = 1 + int(rng() % 30);
    mm::RgbImage src(w, h);
    for (auto& v : src.pixels) v = std::uint8_t(rng());
    // A position (2^-20 px) inside the image: anywhere, or on an edge.
    const auto position = [&](int size) {
      const std::int64_t one = std::int64_t(1) << 20, end = std::int64_t(size) * one;
      switch (rng() % 4) {
        case 0: return std::int64_t(rng() % std::uint32_t(one));            // first pixel
        case 1: return end - 1 - std::int64_t(rng() % std::uint32_t(one));  // last pixel
        default: return std::int64_t((std::uint64_t(rng()) << 20 | rng()) % std::uint64_t(end));
      }
    };
    const mm::core::PlanarKernels& vector = avx2 && trial % 2 ? mm::core::planar_kernels_avx2() : sse41;
    const int n = 1 + int(rng() % (trial % 4 == 0 ? 200 : 24));
    const std::int64_t sx = position(w), sy = position(h), ex = position(w), ey = position(h);
    const std::int64_t dx = n > 1 ? (ex - sx) / (n - 1) : 0, dy = n > 1 ? (ey - sy) / (n - 1) : 0;
    constexpr std::size_t guard = 16;
    for (int bilinear = 0; bilinear < 2; ++bilinear) {
      std::vector<std::uint8_t> a(3 * std::size_t(n) + 2 * guard, 0xA5), b = a;
      const mm::core::PlanarRowFn fs = bilinear ? scalar.bilinear_row : scalar.nearest_row;
      const mm::core::PlanarRowFn fv = bilinear ? vector.bilinear_row : vector.nearest_row;
      fs(a.data() + guard, sx, sy, dx, dy, n, src);
      fv(b.data() + guard, sx, sy, dx, dy, n, src);
      ASSERT_EQ(a, b) << "trial " << trial << (trial % 2 ? " (AVX2)" : "") << " bilinear " << bilinear
                      << " n " << n << " " << w << "x" << h;
      ++runs;
    }
    // Labels: around 0 and 65535 (clamped at either end, or both) and in
    // between, with slopes up to 16 * 2^40.
    std::int64_t label = std::int64_t(rng() % 3 == 0 ? 65535 : rng() % 2 ? 0 : rng() % 65536) << 24;
    label += std::int64_t(std::uint64_t(rng()) << 22 | rng() % (1u << 22)) % (std::int64_t(1) << 30) -
             (std::int64_t(1) << 29);
    const std::int64_t spans[] = {std::int64_t(1) << 10, std::int64_t(1) << 24, std::int64_t(1) << 30,
                                  std::int64_t(1) << 44};
    const std::int64_t span = spans[rng() % 4];
    const std::int64_t step =
        std::int64_t((std::uint64_t(rng()) << 32 | rng()) % std::uint64_t(2 * span)) - span;
    std::vector<std::uint16_t> la(std::size_t(n) + 2 * guard, 0x5A5A), lb = la;
    scalar.labels(la.data() + guard, label, step, n);
    vector.labels(lb.data() + guard, label, step, n);
    ASSERT_EQ(la, lb) << "trial " << trial << " label " << label << " step " << step << " n " << n;
  }
  EXPECT_GT(runs, 30000u);
}
#endif

TEST(SimdKernels, ScalarOverrideIsHonoured) {
  // MMDEC_CPU=scalar (set by the ctest entry of this binary's second run)
  // must leave no extension enabled.
  const char* forced = std::getenv("MMDEC_CPU");
  if (!forced) GTEST_SKIP() << "MMDEC_CPU not set";
  EXPECT_EQ(mm::core::cpu_flags(), 0u);
  EXPECT_EQ(mm::core::merge_two_for_cpu(), &mm::core::merge_two_scalar);
  EXPECT_EQ(&mm::core::planar_kernels_for_cpu(), &mm::core::planar_kernels_scalar());
}

}  // namespace
