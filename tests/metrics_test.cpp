// PSNR and SSIM against values worked out from their definitions: exact
// per-channel errors, masks, noise of growing amplitude, a naive double
// precision SSIM written out here, and the sequence accumulator.
#include "mm/analysis/metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using mm::RgbImage;
using mm::analysis::Psnr;
using mm::analysis::PsnrAccumulator;

constexpr double kInf = std::numeric_limits<double>::infinity();

double db(double mse) {
  return 10.0 * std::log10(255.0 * 255.0 / mse);
}

std::uint8_t clamp8(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

// Smooth gradients plus deterministic texture, values in [lo, hi].
RgbImage textured(int w, int h, int lo = 0, int hi = 255, unsigned seed = 1) {
  RgbImage img(w, h);
  std::mt19937 rng(seed);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double smooth = 0.5 + 0.25 * std::sin(0.21 * x + 1.3 * c) + 0.2 * std::cos(0.17 * y - 0.7 * c);
        const double texture = double(rng() % 41) / 40.0 - 0.5;  // [-0.5, 0.5]
        img.at(x, y)[c] = clamp8(lo + (hi - lo) * std::clamp(smooth + 0.1 * texture, 0.0, 1.0));
      }
    }
  }
  return img;
}

// Zero-mean, roughly Gaussian noise (sum of four uniforms) from raw mt19937
// output, which unlike std::normal_distribution is the same on every library.
std::vector<double> noise(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<double> out(n);
  for (double& v : out) {
    v = 0;
    for (int k = 0; k < 4; ++k) v += double(rng()) / double(std::mt19937::max()) - 0.5;
    v *= std::sqrt(3.0);  // unit variance
  }
  return out;
}

RgbImage add_noise(const RgbImage& img, const std::vector<double>& n, double amplitude) {
  RgbImage out = img;
  for (std::size_t i = 0; i < out.pixels.size(); ++i)
    out.pixels[i] = clamp8(img.pixels[i] + amplitude * n[i]);
  return out;
}

// SSIM written out from its definition in double precision: explicit 11x11
// Gaussian window (sigma 1.5, normalised), border pixels mirrored without
// repeating the edge (BORDER_REFLECT_101: index -1 -> 1, n -> n - 2), as in
// mm::analysis::ssim.
double naive_ssim(const RgbImage& a, const RgbImage& b) {
  double g[11], sum = 0;
  for (int k = 0; k < 11; ++k) sum += g[k] = std::exp(-(k - 5) * (k - 5) / (2 * 1.5 * 1.5));
  for (double& v : g) v /= sum;
  const auto reflect101 = [](int i, int n) { return i < 0 ? -i : i >= n ? 2 * n - 2 - i : i; };
  const double c1 = std::pow(0.01 * 255, 2), c2 = std::pow(0.03 * 255, 2);

  double total = 0;
  for (int c = 0; c < 3; ++c) {
    for (int y = 0; y < a.height; ++y) {
      for (int x = 0; x < a.width; ++x) {
        double mx = 0, my = 0, mxx = 0, myy = 0, mxy = 0;
        for (int dy = -5; dy <= 5; ++dy) {
          for (int dx = -5; dx <= 5; ++dx) {
            const int sx = reflect101(x + dx, a.width), sy = reflect101(y + dy, a.height);
            const double w = g[dx + 5] * g[dy + 5];
            const double u = a.at(sx, sy)[c], v = b.at(sx, sy)[c];
            mx += w * u;
            my += w * v;
            mxx += w * u * u;
            myy += w * v * v;
            mxy += w * u * v;
          }
        }
        const double vx = mxx - mx * mx, vy = myy - my * my, cxy = mxy - mx * my;
        total += (2 * mx * my + c1) * (2 * cxy + c2) / ((mx * mx + my * my + c1) * (vx + vy + c2));
      }
    }
  }
  return total / (3.0 * a.width * a.height);
}

TEST(Psnr, IdenticalImagesAreInfiniteAndSsimIsOne) {
  const RgbImage img = textured(40, 30);
  const Psnr p = mm::analysis::psnr(img, img);
  EXPECT_EQ(p.r, kInf);
  EXPECT_EQ(p.g, kInf);
  EXPECT_EQ(p.b, kInf);
  EXPECT_EQ(p.rgb, kInf);
  EXPECT_EQ(p.mse_rgb, 0.0);
  EXPECT_EQ(p.pixels, 40u * 30u);
  EXPECT_NEAR(mm::analysis::ssim(img, img), 1.0, 1e-9);
}

TEST(Psnr, RedOffByFiveEverywhere) {
  const RgbImage ref = textured(33, 17, 10, 245);
  RgbImage test = ref;
  // Alternate the sign so that a saturating (one-sided) difference would fail.
  for (int y = 0; y < test.height; ++y) {
    for (int x = 0; x < test.width; ++x) {
      std::uint8_t& red = test.at(x, y)[0];
      red = std::uint8_t((x + y) % 2 ? red + 5 : red - 5);
    }
  }
  const Psnr p = mm::analysis::psnr(test, ref);
  EXPECT_NEAR(p.r, db(25.0), 1e-12);
  EXPECT_EQ(p.g, kInf);
  EXPECT_EQ(p.b, kInf);
  EXPECT_NEAR(p.mse_rgb, 25.0 / 3.0, 1e-12);
  EXPECT_NEAR(p.rgb, db(25.0 / 3.0), 1e-12);
  EXPECT_NEAR(p.rgb, 38.9226, 1e-4);  // not the mean of the channel PSNRs, which would be +inf
  EXPECT_EQ(p.pixels, 33u * 17u);
}

TEST(Psnr, MaskIgnoresErrorsOutsideIt) {
  const int w = 20, h = 10;
  const RgbImage ref = textured(w, h, 20, 230);
  RgbImage test = ref;
  std::vector<std::uint8_t> mask(std::size_t(w) * h, 0);
  std::size_t selected = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* px = test.at(x, y);
      if (x < 7 && y >= 2) {  // inside: green off by 3
        mask[std::size_t(y) * w + x] = 255;
        ++selected;
        px[1] = std::uint8_t(px[1] + 3);
      } else {  // outside: everything badly wrong
        for (int c = 0; c < 3; ++c) px[c] = std::uint8_t(255 - px[c]);
      }
    }
  }
  const Psnr p = mm::analysis::psnr(test, ref, &mask);
  EXPECT_EQ(p.pixels, selected);
  EXPECT_EQ(p.r, kInf);
  EXPECT_NEAR(p.g, db(9.0), 1e-12);
  EXPECT_EQ(p.b, kInf);
  EXPECT_NEAR(p.rgb, db(3.0), 1e-12);
  EXPECT_LT(mm::analysis::psnr(test, ref).rgb, 15.0);  // without the mask the errors outside dominate

  const std::vector<std::uint8_t> none(mask.size(), 0);
  const Psnr empty = mm::analysis::psnr(test, ref, &none);
  EXPECT_EQ(empty.pixels, 0u);
  EXPECT_TRUE(std::isnan(empty.rgb));
  EXPECT_TRUE(std::isnan(empty.r));
  EXPECT_TRUE(std::isnan(empty.mse_rgb));

  const std::vector<std::uint8_t> short_mask(mask.size() - 1, 1);
  EXPECT_THROW(mm::analysis::psnr(test, ref, &short_mask), std::invalid_argument);
}

TEST(Ssim, DecreasesAsNoiseGrows) {
  const RgbImage ref = textured(64, 48);
  const std::vector<double> n = noise(ref.pixels.size(), 42);
  double previous_ssim = 1.0, previous_psnr = kInf;
  for (const double amplitude : {1.0, 3.0, 6.0, 12.0, 25.0, 50.0}) {
    const RgbImage test = add_noise(ref, n, amplitude);
    const double s = mm::analysis::ssim(test, ref);
    const double p = mm::analysis::psnr(test, ref).rgb;
    EXPECT_LT(s, previous_ssim) << "amplitude " << amplitude;
    EXPECT_LT(p, previous_psnr) << "amplitude " << amplitude;
    previous_ssim = s;
    previous_psnr = p;
  }
  EXPECT_LT(previous_ssim, 0.5);  // heavy noise really destroys structure
}

TEST(Ssim, ConstantShiftKeepsStructure) {
  const RgbImage ref = textured(64, 48, 60, 245);
  RgbImage test = ref;
  for (std::uint8_t& v : test.pixels) v = std::uint8_t(v + 10);  // ref <= 245, no wrap-around
  const Psnr p = mm::analysis::psnr(test, ref);
  EXPECT_NEAR(p.rgb, 28.1308, 1e-4);  // 10 log10(255^2 / 100)
  EXPECT_NEAR(p.rgb, db(100.0), 1e-12);
  EXPECT_GT(mm::analysis::ssim(test, ref), 0.95);
  EXPECT_LT(mm::analysis::ssim(test, ref), 1.0);
}

TEST(Ssim, MatchesNaiveReference) {
  const RgbImage ref = textured(24, 20, 0, 255, 7);
  const RgbImage test = add_noise(ref, noise(ref.pixels.size(), 3), 15.0);
  const double expected = naive_ssim(test, ref);
  // Both are double precision, so they agree to rounding (~1e-15). The bound
  // is far tighter than 1e-3 on purpose: another border rule (BORDER_REFLECT
  // or BORDER_REPLICATE) moves this value by only 4e-4 to 6e-4.
  EXPECT_NEAR(mm::analysis::ssim(test, ref), expected, 1e-9);
  EXPECT_LT(expected, 0.99);  // a non-trivial value, not the 1 of identical images
  EXPECT_NEAR(mm::analysis::ssim(ref, test), expected, 1e-9);  // symmetric
}

TEST(Metrics, SizeMismatchThrowsNamingBothSizes) {
  const RgbImage a(4, 3), b(3, 4);
  for (const auto& call : {+[](const RgbImage&x, const RgbImage&y) { (void)mm::analysis::psnr(x, y); },
                           +[](const RgbImage&x, const RgbImage&y) { (void)mm::analysis::ssim(x, y); }}) {
    try {
      call(a, b);
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("4x3"), std::string::npos) << msg;
      EXPECT_NE(msg.find("3x4"), std::string::npos) << msg;
    }
  }
  RgbImage broken(4, 3);
  broken.pixels.pop_back();  // buffer not matching width x height
  EXPECT_THROW(mm::analysis::psnr(broken, a), std::invalid_argument);
}

TEST(PsnrAccumulator, TotalComesFromSummedSquaredError) {
  const RgbImage ref = textured(16, 12, 10, 245);
  RgbImage off1 = ref, off2 = ref;
  for (std::uint8_t& v : off1.pixels) v = std::uint8_t(v + 1);  // MSE 1
  for (std::uint8_t& v : off2.pixels) v = std::uint8_t(v - 2);  // MSE 4
  const Psnr f1 = mm::analysis::psnr(off1, ref), f2 = mm::analysis::psnr(off2, ref);
  ASSERT_NEAR(f1.mse_rgb, 1.0, 1e-12);
  ASSERT_NEAR(f2.mse_rgb, 4.0, 1e-12);

  PsnrAccumulator acc;
  acc.add(f1);
  acc.add(f2);
  const Psnr t = acc.total();
  EXPECT_EQ(acc.frames(), 2u);
  EXPECT_EQ(t.pixels, 2u * 16u * 12u);
  EXPECT_NEAR(t.mse_rgb, 2.5, 1e-12);
  EXPECT_NEAR(t.rgb, db(2.5), 1e-9);
  EXPECT_NEAR(t.r, db(2.5), 1e-9);
  EXPECT_NEAR(t.g, db(2.5), 1e-9);
  EXPECT_NEAR(t.b, db(2.5), 1e-9);
  // The mean of the frame PSNRs is higher (more flattering) than the total.
  EXPECT_NEAR(acc.mean_of_frame_psnr(), (db(1.0) + db(4.0)) / 2, 1e-9);
  EXPECT_GT(acc.mean_of_frame_psnr(), t.rgb + 0.1);

  // An exact frame adds pixels but no error: the total stays finite.
  acc.add(mm::analysis::psnr(ref, ref));
  EXPECT_NEAR(acc.total().mse_rgb, 5.0 / 3.0, 1e-12);
  EXPECT_NEAR(acc.total().r, db(5.0 / 3.0), 1e-9);
  EXPECT_EQ(acc.mean_of_frame_psnr(), kInf);
}

TEST(PsnrAccumulator, FramesAreWeightedByPixelCountAndEmptyIsNaN) {
  PsnrAccumulator acc;
  EXPECT_EQ(acc.total().pixels, 0u);
  EXPECT_TRUE(std::isnan(acc.total().rgb));
  EXPECT_TRUE(std::isnan(acc.mean_of_frame_psnr()));

  const RgbImage small = textured(4, 4, 10, 245), big = textured(12, 4, 10, 245);
  RgbImage small_off = small, big_off = big;
  for (std::uint8_t& v : small_off.pixels) v = std::uint8_t(v + 4);  // MSE 16 over 16 pixels
  for (std::uint8_t& v : big_off.pixels) v = std::uint8_t(v + 2);    // MSE 4 over 48 pixels
  acc.add(mm::analysis::psnr(small_off, small));
  acc.add(mm::analysis::psnr(big_off, big));
  acc.add(Psnr{});  // pixels == 0: ignored
  EXPECT_EQ(acc.frames(), 2u);
  EXPECT_NEAR(acc.total().mse_rgb, (16.0 * 16 + 4.0 * 48) / 64, 1e-12);
}

}  // namespace

TEST(QualitySteadiness, AKeyframeAboveItsInBetweensIsTheSwing) {
  // Keyframes at 40 dB every 4 frames, in-betweens at 30.
  std::vector<double> psnr;
  for (int f = 0; f < 9; ++f) psnr.push_back(f % 4 == 0 ? 40.0 : 30.0);
  const mm::analysis::QualitySteadiness q = mm::analysis::quality_steadiness(psnr);
  EXPECT_NEAR(q.mean, (3 * 40.0 + 6 * 30.0) / 9, 1e-9);
  EXPECT_NEAR(q.worst_below, q.mean - 30.0, 1e-9);
  EXPECT_NEAR(q.largest_from, 40.0 - q.mean, 1e-9);
  EXPECT_NEAR(q.swing, 10.0, 1e-9);  // frame 0 against frame 1 alone, frame 4 against 3 and 5
  EXPECT_EQ(q.swing_frame, 0u);
}

TEST(QualitySteadiness, ExactFramesAreLeftOutAndASteadySequenceHasNoSwing) {
  const double inf = std::numeric_limits<double>::infinity();
  const mm::analysis::QualitySteadiness q = mm::analysis::quality_steadiness({inf, 35.0, 35.0, inf, 35.0});
  EXPECT_DOUBLE_EQ(q.mean, 35.0);
  EXPECT_DOUBLE_EQ(q.swing, 0.0);
  EXPECT_DOUBLE_EQ(q.largest_from, 0.0);
  const mm::analysis::QualitySteadiness ramp = mm::analysis::quality_steadiness({30.0, 31.0, 36.0, 33.0});
  EXPECT_NEAR(ramp.swing, 4.0, 1e-9);  // 36 against (31 + 33) / 2
  EXPECT_EQ(ramp.swing_frame, 2u);
}
