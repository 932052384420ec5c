// motion_model 2's drawing (core/planar_block.cpp, spec.md 5.1.5): a planar
// block drawn backward covers its whole image in the view, without cracks,
// whether the view copies, magnifies, rotates or tilts it, and is skipped
// when the view folds, stretches it too far or sees it from behind.
#include "mm/core/planar_block.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "mm/bitstream/fixed_point.h"
#include "mm/core/block_mover.h"
#include "mm/core/canvas.h"

namespace {

constexpr int kWidth = 96, kHeight = 80;

// A 3x3 homography H (row-major, pixels) as params: M = H in 2^-28, e = 0
// (every point at infinity), so disparity does not move anything.
mm::bs::ProjectiveParams homography(const double h[9], const double e[3] = nullptr) {
  mm::bs::ProjectiveParams p;
  const double scale = std::ldexp(1.0, mm::bs::kProjectiveFracBits);
  for (int i = 0; i < 9; ++i) p.m[i] = std::int64_t(std::llround(h[i] * scale));
  for (int i = 0; i < 3; ++i) p.e[i] = e ? std::int64_t(std::llround(e[i])) : 0;
  return p;
}

mm::RgbImage gradient_image() {
  mm::RgbImage img(kWidth, kHeight);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      std::uint8_t* p = img.at(x, y);
      p[0] = std::uint8_t(x * 2);
      p[1] = std::uint8_t(y * 3);
      p[2] = std::uint8_t((x * 7 + y * 13) & 255);
    }
  return img;
}

mm::bs::Block block(int x, int y, int log2, int disparity = 1000, int gx = 0, int gy = 0) {
  mm::bs::Block b;
  b.x = std::uint16_t(x);
  b.y = std::uint16_t(y);
  b.size_log2 = std::uint8_t(log2);
  b.disparity = b.parallax = std::uint16_t(disparity);
  b.gradient_x = gx;
  b.gradient_y = gy;
  return b;
}

struct Drawn {
  mm::core::Canvas canvas;
  bool placed = false;
};

// Draws one block of `src` with `params` into a fresh single-layer canvas.
void draw(const mm::bs::Block& b, const mm::RgbImage& src, const mm::bs::ProjectiveParams& params,
          bool bilinear, Drawn& d) {
  d.canvas.reset(kWidth, kHeight, 1);
  mm::core::SourceParams sp;
  sp.projective = params;
  mm::core::PlacedBlock p;
  d.placed = mm::core::place_block(b, src, mm::bs::kMotionModelPlanar, sp,
                                   bilinear ? mm::core::Resampling::bilinear : mm::core::Resampling::nearest,
                                   kWidth, kHeight, p);
  if (d.placed) mm::core::draw_placed(p, p.y0, p.y1, src, d.canvas.pointers(0));
}

bool covered(Drawn& d, int x, int y) {
  return d.canvas.pointers(0).covered[std::size_t(y) * kWidth + x] != 0;
}

TEST(PlanarBlock, UnderTheIdentityABlockIsCopiedExactlyInBothResamplings) {
  const mm::RgbImage src = gradient_image();
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (bool bilinear : {false, true}) {
    Drawn d;
    draw(block(16, 8, 4), src, homography(id), bilinear, d);
    ASSERT_TRUE(d.placed);
    const mm::core::LayerPointers l = d.canvas.pointers(0);
    int count = 0;
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) {
        const bool inside = x >= 16 && x < 32 && y >= 8 && y < 24;
        ASSERT_EQ(covered(d, x, y), inside) << x << "," << y << " bilinear " << bilinear;
        if (!inside) continue;
        ++count;
        for (int c = 0; c < 3; ++c) ASSERT_EQ(l.rgb[3 * (std::size_t(y) * kWidth + x) + c], src.at(x, y)[c]);
        // The label is the view's disparity: the same as the source's here.
        ASSERT_EQ(l.label[std::size_t(y) * kWidth + x], 1000);
      }
    EXPECT_EQ(count, 256);
  }
}

TEST(PlanarBlock, AMagnifiedBlockHasNoCracks) {
  const mm::RgbImage src = gradient_image();
  // 2.5x about the origin: the 8x8 block at (4, 4) covers [10, 30)^2.
  const double zoom[9] = {2.5, 0, 0, 0, 2.5, 0, 0, 0, 1};
  for (bool bilinear : {false, true}) {
    Drawn d;
    draw(block(4, 4, 3), src, homography(zoom), bilinear, d);
    ASSERT_TRUE(d.placed);
    for (int y = 10; y < 30; ++y)
      for (int x = 10; x < 30; ++x) ASSERT_TRUE(covered(d, x, y)) << x << "," << y;
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x)
        if (x < 9 || x > 30 || y < 9 || y > 30) {
          ASSERT_FALSE(covered(d, x, y)) << x << "," << y;
        }
  }
}

TEST(PlanarBlock, ARotatedBlockCoversItsRotatedSquare) {
  const mm::RgbImage src = gradient_image();
  // 30 degrees about (48, 40).
  const double a = 30 * M_PI / 180, c = std::cos(a), s = std::sin(a);
  const double rot[9] = {c, -s, 48 - c * 48 + s * 40, s, c, 40 - s * 48 - c * 40, 0, 0, 1};
  Drawn d;
  draw(block(32, 24, 5), src, homography(rot), true, d);
  ASSERT_TRUE(d.placed);
  // Every pixel whose exact inverse lies half a pixel inside the block is
  // drawn; none whose inverse lies half a pixel outside it is.
  int drawn = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const double u = x + 0.5 - 48, v = y + 0.5 - 40;
      const double sx = c * u + s * v + 48, sy = -s * u + c * v + 40;
      const double in = std::min(std::min(sx - 32, 64 - sx), std::min(sy - 24, 56 - sy));
      if (in > 0.5) {
        ASSERT_TRUE(covered(d, x, y)) << x << "," << y;
      }
      if (in < -0.5) {
        ASSERT_FALSE(covered(d, x, y)) << x << "," << y;
      }
      drawn += covered(d, x, y);
    }
  EXPECT_NEAR(drawn, 1024, 64);
}

TEST(PlanarBlock, ATiltedPlaneMovesEachPixelByItsOwnDisparity) {
  const mm::RgbImage src = gradient_image();
  // A sideways camera move: x' = x + e_x * d / 2^28 / 16 per unit of
  // disparity, so a plane whose disparity grows along x stretches the block.
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double e[3] = {std::ldexp(1.0, 28 + 4) / 1000.0, 0, 0};  // 1 px per 1000 disparity steps
  // 4000 at the anchor, +1000 per pixel: pixel at offset u moves by 4 + u px.
  const int gx = 1000 << 8;
  Drawn d;
  draw(block(8, 8, 3, 4000, gx, 0), src, homography(id, e), false, d);
  ASSERT_TRUE(d.placed);
  // The 8 columns [8, 16) stretch to twice their width around the anchor
  // (12 -> 16): [8 + 4 - 4, 16 + 4 + 4) = [8, 24).
  for (int y = 8; y < 16; ++y)
    for (int x = 9; x < 23; ++x) ASSERT_TRUE(covered(d, x, y)) << x << "," << y;
  EXPECT_FALSE(covered(d, 25, 12));
  // Labels follow the plane: larger to the right.
  const mm::core::LayerPointers l = d.canvas.pointers(0);
  EXPECT_LT(l.label[12 * kWidth + 10], l.label[12 * kWidth + 20]);
}

TEST(PlanarBlock, FoldedOverStretchedOrBehindTheCameraIsNotDrawn) {
  const mm::RgbImage src = gradient_image();
  const double mirror[9] = {-1, 0, 95, 0, 1, 0, 0, 0, 1};
  const double stretch[9] = {20, 0, 0, 0, 1, 0, 0, 0, 1};
  const double behind[9] = {1, 0, 0, 0, 1, 0, 0, 0, -1};
  for (const double* h : {mirror, stretch, behind}) {
    Drawn d;
    draw(block(4, 4, 2), src, homography(h), true, d);
    EXPECT_FALSE(d.placed);
  }
  mm::core::PlanarWarp w;
  EXPECT_FALSE(mm::core::planar_warp(block(4, 4, 2), kWidth, kHeight, homography(mirror), w));
}

// spec.md 5.1.5's draw_planar written out per pixel, from a placed block's
// rectangle, start values and steps (SX0, 16 Uxx, ...): what draw_warped,
// with its per-row ranges, incremental positions and vector kernels, must
// reproduce byte for byte.
void reference_draw(const mm::core::PlacedBlock& p, const mm::RgbImage& src, std::vector<std::uint8_t>& rgb,
                    std::vector<std::uint16_t>& label, std::vector<std::uint8_t>& cov) {
  const mm::core::PlanarPlacement& q = p.planar;
  const int w = src.width, h = src.height;
  for (int y = p.y0; y < p.y1; ++y)
    for (int x = p.x0; x < p.x1; ++x) {
      const std::int64_t i = x - p.x0, j = y - p.y0;
      const std::int64_t sx = q.sx + q.sx_step_x * i + q.sx_step_y * j;
      const std::int64_t sy = q.sy + q.sy_step_x * i + q.sy_step_y * j;
      const std::int64_t l = q.label + q.label_step_x * i + q.label_step_y * j;
      if (sx < q.src_x0 || sx >= q.src_x1 || sy < q.src_y0 || sy >= q.src_y1) continue;
      const std::size_t at = std::size_t(y) * std::size_t(w) + std::size_t(x);
      std::uint8_t* o = &rgb[3 * at];
      if (!p.bilinear) {
        const std::uint8_t* s = src.at(int(sx >> 20), int(sy >> 20));
        for (int c = 0; c < 3; ++c) o[c] = s[c];
      } else {
        const std::int64_t tx = (sx - (1 << 19)) >> 16, ty = (sy - (1 << 19)) >> 16;
        const int fx = int(tx & 15), fy = int(ty & 15);
        const int ix = int(tx >> 4), iy = int(ty >> 4);
        const int xa = std::clamp(ix, 0, w - 1), xb = std::clamp(ix + 1, 0, w - 1);
        const int ya = std::clamp(iy, 0, h - 1), yb = std::clamp(iy + 1, 0, h - 1);
        const int w00 = (16 - fx) * (16 - fy), w10 = fx * (16 - fy), w01 = (16 - fx) * fy, w11 = fx * fy;
        for (int c = 0; c < 3; ++c)
          o[c] = std::uint8_t((w00 * src.at(xa, ya)[c] + w10 * src.at(xb, ya)[c] + w01 * src.at(xa, yb)[c] +
                               w11 * src.at(xb, yb)[c] + 128) >>
                              8);
      }
      label[at] = std::uint16_t(std::clamp<std::int64_t>(l >> 24, 0, 65535));
      cov[at] = 1;
    }
}

TEST(PlanarBlock, DrawingEqualsThePerPixelFormulaOfTheSpec) {
  std::mt19937 rng(2026);
  mm::RgbImage src(kWidth, kHeight);
  for (auto& v : src.pixels) v = std::uint8_t(rng());
  const auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * std::uniform_real_distribution<double>(0, 1)(rng);
  };
  int drawn_blocks = 0, edge_blocks = 0, constant_rows = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    // A random similarity with some shear and perspective about a random
    // centre, and a sideways move that gives the plane parallax.
    // A quarter of them without rotation, shear or perspective, where the
    // rows' source positions step along one axis only.
    const bool aligned = trial % 4 == 0;
    const double a = aligned ? 0 : uniform(-0.6, 0.6), zoom = uniform(0.3, 3);
    const double shear = aligned ? 0 : uniform(-0.3, 0.3), tilt = aligned ? 0 : 0.002;
    const double cx = uniform(0, kWidth), cy = uniform(0, kHeight);
    const double c = std::cos(a) * zoom, s = std::sin(a) * zoom;
    const double m[9] = {c,
                         -s + shear,
                         cx - c * cx + s * cy + uniform(-20, 20),
                         s,
                         c,
                         cy - s * cx - c * cy + uniform(-20, 20),
                         uniform(-tilt, tilt),
                         uniform(-tilt, tilt),
                         1};
    const double e[3] = {uniform(-1, 1) * std::ldexp(1.0, 28 + 4) / 1000.0,
                         aligned ? 0 : uniform(-1, 1) * std::ldexp(1.0, 28 + 4) / 1000.0,
                         aligned ? 0 : uniform(-0.2, 0.2) * 1e4};
    const int log2 = int(rng() % 7);
    const int size = 1 << log2;
    const int bx = int(rng() % std::uint32_t(kWidth)), by = int(rng() % std::uint32_t(kHeight));
    const int disparity = rng() % 8 == 0 ? int(rng() % 64) : int(rng() % 65536);
    const int gx = int(rng() % 4 == 0 ? 0 : (int(rng() % 4001) - 2000) << 8);
    const int gy = int(rng() % 4 == 0 ? 0 : (int(rng() % 4001) - 2000) << 8);
    const mm::bs::Block b = block(bx, by, log2, disparity, gx, gy);
    const bool bilinear = rng() % 2 == 0;
    mm::core::SourceParams sp;
    sp.projective = homography(m, e);
    mm::core::PlacedBlock p;
    if (!mm::core::place_block(b, src, mm::bs::kMotionModelPlanar, sp,
                               bilinear ? mm::core::Resampling::bilinear : mm::core::Resampling::nearest,
                               kWidth, kHeight, p))
      continue;
    ++drawn_blocks;
    constant_rows += p.planar.sx_step_y == 0 || p.planar.sy_step_x == 0;
    edge_blocks += bx + size >= kWidth || by + size >= kHeight || p.x0 == 0 || p.y0 == 0;
    const std::size_t pixels = std::size_t(kWidth) * kHeight;
    std::vector<std::uint8_t> rgb(3 * pixels, 7), cov(pixels, 0);
    std::vector<std::uint16_t> label(pixels, 9);
    reference_draw(p, src, rgb, label, cov);
    // Drawn in bands of random heights, as the bins split it.
    mm::core::Canvas canvas;
    canvas.reset(kWidth, kHeight, 1);
    mm::core::LayerPointers l = canvas.pointers(0);
    std::fill(l.rgb, l.rgb + 3 * pixels, std::uint8_t(7));
    std::fill(l.label, l.label + pixels, std::uint16_t(9));
    for (int y = p.y0; y < p.y1;) {
      const int rows = 1 + int(rng() % 20);
      mm::core::draw_placed(p, y, std::min(y + rows, p.y1), src, l);
      y += rows;
    }
    ASSERT_TRUE(std::equal(cov.begin(), cov.end(), l.covered)) << "trial " << trial;
    ASSERT_TRUE(std::equal(label.begin(), label.end(), l.label)) << "trial " << trial;
    ASSERT_TRUE(std::equal(rgb.begin(), rgb.end(), l.rgb)) << "trial " << trial << " bilinear " << bilinear;
  }
  EXPECT_GT(drawn_blocks, 1000);
  EXPECT_GT(edge_blocks, 100);
  EXPECT_GT(constant_rows, 100);
}

}  // namespace
