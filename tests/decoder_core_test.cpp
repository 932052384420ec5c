// The decoder's integer rules on hand-made inputs whose right answer can be
// worked out on paper (spec.md section 5).
#include <gtest/gtest.h>

#include <random>

#include "hole_fill_reference.h"
#include "mm/bitstream/fixed_point.h"
#include "mm/core/synthesize.h"

namespace {

using mm::bs::Block;
using mm::bs::trajectory_displacement;

mm::RgbImage solid(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  mm::RgbImage img(w, h);
  for (std::size_t i = 0; i < img.pixels.size(); i += 3) {
    img.pixels[i] = r;
    img.pixels[i + 1] = g;
    img.pixels[i + 2] = b;
  }
  return img;
}

Block block(int x, int y, int log2, int source, int lx, int ly, std::uint16_t disparity) {
  Block b;
  b.x = std::uint16_t(x);
  b.y = std::uint16_t(y);
  b.size_log2 = std::uint8_t(log2);
  b.source = std::uint8_t(source);
  b.linear_x = lx;
  b.linear_y = ly;
  b.disparity = disparity;
  return b;
}

TEST(Trajectory, RoundsHalfUpIncludingNegatives) {
  const std::uint32_t half = 1u << 15;                  // t = 0.5
  EXPECT_EQ(trajectory_displacement(3, 0, half), 2);    // 1.5 -> 2
  EXPECT_EQ(trajectory_displacement(-3, 0, half), -1);  // -1.5 -> -1 (half up, not away from zero)
  EXPECT_EQ(trajectory_displacement(-5, 0, half), -2);  // -2.5 -> -2
  EXPECT_EQ(trajectory_displacement(16, 0, 65536), 16);
  EXPECT_EQ(trajectory_displacement(0, 64, half), 16);  // 64 * 0.25
  EXPECT_EQ(trajectory_displacement(100, -40, 0), 0);
}

TEST(Trajectory, LargestCoefficientsDoNotOverflow) {
  const std::int32_t c = mm::bs::kMaxCoefficient;
  EXPECT_EQ(trajectory_displacement(c, c, 65536), 2 * c);
  EXPECT_EQ(trajectory_displacement(-c, -c, 65536), -2 * c);
}

TEST(Projective, IdentityLeavesAnchorsInPlaceAndTheEpipoleMovesByParallax) {
  mm::bs::ProjectiveParams p = mm::bs::identity_projective();
  std::int32_t dx = 1, dy = 1;
  ASSERT_TRUE(mm::bs::projective_displacement(p, 100 * 16 + 8, 50 * 16, 1234, dx, dy));
  EXPECT_EQ(dx, 0);
  EXPECT_EQ(dy, 0);
  // e = (2^28 * 16 * 3 / 1000, 0, 0): 3 px per 1000 parallax steps.
  p.e[0] = (std::int64_t(1) << 28) * 16 * 3 / 1000;
  ASSERT_TRUE(mm::bs::projective_displacement(p, 100 * 16, 50 * 16, 1000, dx, dy));
  EXPECT_EQ(dx, 48);  // 3 px in 1/16 px
  EXPECT_EQ(dy, 0);
  // Behind the camera: not drawn.
  p.m[8] = -p.m[8];
  EXPECT_FALSE(mm::bs::projective_displacement(p, 0, 0, 0, dx, dy));
}

TEST(Projective, ExtremeParamsStayInsideTheDisplacementBound) {
  mm::bs::ProjectiveParams p;
  for (int i = 0; i < 9; ++i)
    p.m[i] = (i % 3 == 2) ? mm::bs::kMaxProjectiveShift : mm::bs::kMaxProjectiveLinear;
  p.m[6] = p.m[7] = 0;
  p.m[8] = 1;  // nearly at infinity: huge quotients, clamped
  p.e[0] = p.e[1] = mm::bs::kMaxProjectiveEpipole;
  p.e[2] = 0;
  std::int32_t dx = 0, dy = 0;
  ASSERT_TRUE(mm::bs::projective_displacement(p, 16383 * 16, 16383 * 16, 65535, dx, dy));
  EXPECT_EQ(dx, mm::bs::kMaxDisplacement);
  EXPECT_EQ(dy, mm::bs::kMaxDisplacement);
  // The most negative corner: every term at its negative bound.
  for (auto& m : p.m) m = -m;
  p.m[8] = 1;
  p.e[0] = p.e[1] = -mm::bs::kMaxProjectiveEpipole;
  ASSERT_TRUE(mm::bs::projective_displacement(p, 16383 * 16, 16383 * 16, 65535, dx, dy));
  EXPECT_EQ(dx, -mm::bs::kMaxDisplacement);
}

TEST(ArcParams, WeightsFollowTAndNeverVanish) {
  const auto mid = mm::core::arc_params(1u << 15);
  EXPECT_EQ(mid.sources[0].weight, 128u);
  EXPECT_EQ(mid.sources[1].weight, 128u);
  EXPECT_EQ(mid.sources[1].s, 1u << 15);
  const auto start = mm::core::arc_params(0);
  EXPECT_EQ(start.sources[1].weight, 1u);
  EXPECT_EQ(start.sources[0].weight + start.sources[1].weight, 256u);
  const auto end = mm::core::arc_params(65536);
  EXPECT_EQ(end.sources[0].weight, 1u);
}

TEST(Synthesis, BlockMovesByItsRoundedDisplacement) {
  const mm::RgbImage a = solid(8, 4, 200, 0, 0), b = solid(8, 4, 0, 0, 0);
  mm::bs::Face face;
  face.blocks = {block(0, 0, 1, 0, 3 * 16, 16, 100)};  // 2x2 block, moves (3, 1) at t = 1
  const mm::RgbImage* sources[2] = {&a, &b};
  mm::core::SynthesisScratch scratch;
  mm::RgbImage out;
  mm::core::SynthesisOptions no_fill;
  no_fill.fill = false;
  // t = 0.5: displacement (1.5, 0.5) rounds to (2, 1).
  const auto stats =
      mm::core::synthesize(face, sources, mm::core::arc_params(1u << 15), no_fill, scratch, out);
  EXPECT_EQ(stats.uncovered, 8u * 4u - 4u);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      const bool inside = x >= 2 && x < 4 && y >= 1 && y < 3;
      EXPECT_EQ(out.at(x, y)[0], inside ? 200 : 0) << x << "," << y;
    }
}

TEST(Synthesis, SameSurfaceBlendsByTAndNearerWins) {
  const mm::RgbImage a = solid(4, 1, 200, 100, 0), b = solid(4, 1, 0, 100, 200);
  const mm::RgbImage* sources[2] = {&a, &b};
  mm::bs::Face face;
  // Pixel 0: both sources, same surface. Pixel 1: B is much nearer. Pixel 2: only A.
  face.blocks = {block(0, 0, 0, 0, 0, 0, 1000), block(0, 0, 0, 1, 0, 0, 1010), block(1, 0, 0, 0, 0, 0, 1000),
                 block(1, 0, 0, 1, 0, 0, 30000), block(2, 0, 0, 0, 0, 0, 500)};
  mm::core::SynthesisScratch scratch;
  mm::RgbImage out;
  mm::core::SynthesisOptions no_fill;
  no_fill.fill = false;
  const std::uint32_t t = 16384;  // t = 0.25: weights 192 (A) and 64 (B)
  const auto stats = mm::core::synthesize(face, sources, mm::core::arc_params(t), no_fill, scratch, out);
  EXPECT_EQ(out.at(0, 0)[0], (192 * 200 + 128) >> 8);
  EXPECT_EQ(out.at(0, 0)[2], (64 * 200 + 128) >> 8);
  EXPECT_EQ(out.at(1, 0)[0], 0);
  EXPECT_EQ(out.at(1, 0)[2], 200);
  EXPECT_EQ(out.at(2, 0)[0], 200);
  EXPECT_EQ(stats.uncovered, 1u);
}

TEST(Synthesis, LaterBlockOfOneSourceOverwritesEarlier) {
  mm::RgbImage a = solid(2, 1, 10, 10, 10);
  a.at(1, 0)[0] = 250;
  const mm::RgbImage* sources[2] = {&a, &a};
  mm::bs::Face face;
  // Pixel 1 moves onto pixel 0 and is drawn later: it hides pixel 0.
  face.blocks = {block(0, 0, 0, 0, 0, 0, 100), block(1, 0, 0, 0, -16, 0, 2000)};
  mm::core::SynthesisScratch scratch;
  mm::RgbImage out;
  mm::core::synthesize(face, sources, mm::core::arc_params(65536), {}, scratch, out);
  EXPECT_EQ(out.at(0, 0)[0], 250);
}

TEST(HoleFill, DisocclusionFillsFromTheBackgroundSide) {
  // Near object on the left (label 40000), far wall on the right (label 1000),
  // a 3-pixel gap between them.
  mm::RgbImage img(10, 3);
  std::vector<std::uint8_t> coverage(30, 1);
  std::vector<std::uint16_t> labels(30, 0);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 10; ++x) {
      const std::size_t i = std::size_t(y * 10 + x);
      if (x < 4) {
        img.at(x, y)[0] = 250;
        labels[i] = 40000;
      } else if (x < 7) {
        coverage[i] = 0;
      } else {
        img.at(x, y)[1] = 180;
        labels[i] = 1000;
      }
    }
  const auto stats = mm::core::fill_holes(img, coverage, labels);
  EXPECT_EQ(stats.holes, 9u);
  for (int y = 0; y < 3; ++y)
    for (int x = 4; x < 7; ++x) {
      EXPECT_EQ(img.at(x, y)[0], 0) << "the occluder must not smear into the hole";
      EXPECT_EQ(img.at(x, y)[1], 180);
    }
  for (std::uint8_t c : coverage) EXPECT_EQ(c, 1);
}

TEST(HoleFill, CrackClosesWithTheSurfaceAroundIt) {
  // One surface with two colours either side of a 1-pixel crack: the crack
  // takes their rounded mean.
  mm::RgbImage img(3, 1);
  img.at(0, 0)[2] = 100;
  img.at(2, 0)[2] = 201;
  std::vector<std::uint8_t> coverage = {1, 0, 1};
  std::vector<std::uint16_t> labels = {5000, 0, 5100};
  mm::core::fill_holes(img, coverage, labels);
  EXPECT_EQ(img.at(1, 0)[2], 151);  // (100 + 201 + 1) / 2
}

// The decoder's fill visits only the holes; it must give the bytes of the
// spec's whole-frame formulation on every kind of hole: scattered pixels,
// cracks, wide disocclusions, whole rows and columns (two passes), edges.
TEST(HoleFill, EqualsTheSpecFormulationOnRandomHoles) {
  std::mt19937 rng(12345);
  int two_pass_cases = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 1 + int(rng() % 40), h = 1 + int(rng() % 30);
    const std::size_t n = std::size_t(w) * std::size_t(h);
    mm::RgbImage img(w, h);
    for (auto& v : img.pixels) v = std::uint8_t(rng());
    std::vector<std::uint8_t> coverage(n, 1);
    std::vector<std::uint16_t> labels(n);
    for (auto& l : labels) l = std::uint16_t(rng() % 4 == 0 ? rng() : 1000 + rng() % 200);
    const int density = int(rng() % 100);
    for (std::size_t i = 0; i < n; ++i)
      if (int(rng() % 100) < density) coverage[i] = 0;
    // Uncovered rectangles, sometimes a whole row or column band.
    for (int r = int(rng() % 4); r > 0; --r) {
      const int x0 = int(rng() % unsigned(w)), y0 = int(rng() % unsigned(h));
      const int x1 = rng() % 3 == 0 ? w : x0 + 1 + int(rng() % unsigned(w - x0));
      const int y1 = rng() % 3 == 0 ? h : y0 + 1 + int(rng() % unsigned(h - y0));
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) coverage[std::size_t(y) * std::size_t(w) + std::size_t(x)] = 0;
    }
    mm::RgbImage ref_img = img;
    std::vector<std::uint8_t> ref_coverage = coverage;
    std::vector<std::uint16_t> ref_labels = labels;
    mm::test::fill_holes_reference(ref_img, ref_coverage, ref_labels);
    const auto stats = mm::core::fill_holes(img, coverage, labels);
    two_pass_cases += stats.rounds == 2;
    ASSERT_EQ(img.pixels, ref_img.pixels) << "trial " << trial << ", " << w << "x" << h;
    ASSERT_EQ(coverage, ref_coverage) << "trial " << trial;
    ASSERT_EQ(labels, ref_labels) << "trial " << trial;
  }
  EXPECT_GT(two_pass_cases, 10) << "the trials must reach the second pass";
}

TEST(Synthesis, BilinearAtWholePixelOffsetsEqualsNearest) {
  mm::RgbImage a(8, 8);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) a.pixels[i] = std::uint8_t(i * 37 % 251);
  const mm::RgbImage* sources[2] = {&a, &a};
  mm::bs::Face face;
  face.blocks = {block(0, 0, 2, 0, 32, 16, 10), block(4, 4, 2, 0, -16, -32, 20)};
  mm::core::SynthesisScratch scratch;
  mm::RgbImage near_out, bil_out;
  mm::core::SynthesisOptions opt;
  mm::core::synthesize(face, sources, mm::core::arc_params(65536), opt, scratch, near_out);
  opt.resampling = mm::core::Resampling::bilinear;
  mm::core::synthesize(face, sources, mm::core::arc_params(65536), opt, scratch, bil_out);
  EXPECT_EQ(near_out.pixels, bil_out.pixels);
}

TEST(Synthesis, BilinearHalfPixelAveragesNeighbours) {
  mm::RgbImage a(4, 1);
  a.at(0, 0)[0] = 0;
  a.at(1, 0)[0] = 100;
  a.at(2, 0)[0] = 200;
  a.at(3, 0)[0] = 250;
  const mm::RgbImage* sources[2] = {&a, &a};
  mm::bs::Face face;
  face.blocks = {block(0, 0, 2, 0, 8, 0, 10)};  // +0.5 px at t = 1
  mm::core::SynthesisScratch scratch;
  mm::RgbImage out;
  mm::core::SynthesisOptions opt;
  opt.resampling = mm::core::Resampling::bilinear;
  opt.fill = false;
  mm::core::synthesize(face, sources, mm::core::arc_params(65536), opt, scratch, out);
  // +0.5 rounds to a whole shift of 1 with remainder -0.5: pixel X samples
  // the source at X - 0.5.
  EXPECT_EQ(out.at(1, 0)[0], 50);
  EXPECT_EQ(out.at(2, 0)[0], 150);
  EXPECT_EQ(out.at(3, 0)[0], 225);
}

TEST(Synthesis, BlocksFarOutsideTheFrameAreClippedSafely) {
  const mm::RgbImage a = solid(4, 4, 9, 9, 9);
  const mm::RgbImage* sources[2] = {&a, &a};
  mm::bs::Face face;
  const std::int32_t far = mm::bs::kMaxCoefficient;
  face.blocks = {block(0, 0, 2, 0, far, -far, 10), block(0, 0, 8, 1, -far, far, 10)};
  mm::core::SynthesisScratch scratch;
  mm::RgbImage out;
  const auto stats = mm::core::synthesize(face, sources, mm::core::arc_params(40000), {}, scratch, out);
  EXPECT_EQ(stats.uncovered, 16u);
  EXPECT_EQ(stats.fill.rounds, 0u) << "nothing to fill from";
}

}  // namespace

namespace {

// The whole list drawn in order into whole-frame layers, merged and filled:
// the spec's formulation of 5.3-5.4, against which the decoder's banded,
// threaded drawing is checked.
mm::RgbImage synthesize_whole_frame(const mm::bs::Face& face, std::span<const mm::RgbImage* const> sources,
                                    const mm::core::FrameParams& params, mm::core::Resampling mode) {
  mm::core::Canvas canvas;
  canvas.reset(sources[0]->width, sources[0]->height, int(sources.size()));
  mm::core::move_blocks(face, sources, params, mode, canvas);
  std::uint32_t weights[3];
  for (int s = 0; s < 3; ++s) weights[s] = params.sources[s].weight;
  mm::RgbImage out;
  if (canvas.resolve(weights, out) > 0) mm::core::fill_holes(out, canvas.coverage(), canvas.labels());
  return out;
}

}  // namespace

// Blocks of every size, overlapping across band boundaries, some far out of
// the frame, from two or three sources: the decoder's bands and threads must
// give the bytes of drawing the whole list in order.
TEST(Synthesis, BandsAndThreadsEqualDrawingTheWholeListInOrder) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 60; ++trial) {
    const int w = 1 + int(rng() % 90), h = 1 + int(rng() % 70);
    const int source_count = 2 + int(rng() % 2);
    std::vector<mm::RgbImage> images;
    for (int s = 0; s < source_count; ++s) {
      images.emplace_back(w, h);
      for (auto& v : images.back().pixels) v = std::uint8_t(rng());
    }
    const mm::RgbImage* sources[3] = {&images[0], &images[1], source_count > 2 ? &images[2] : nullptr};
    mm::bs::Face face;
    face.source_count = std::uint8_t(source_count);
    const int blocks = int(rng() % 300);
    for (int k = 0; k < blocks; ++k) {
      const int log2 = int(rng() % 6);
      const int far = rng() % 20 == 0 ? 4096 : 1;
      face.blocks.push_back(block(int(rng() % unsigned(w)), int(rng() % unsigned(h)), log2,
                                  int(rng() % unsigned(source_count)), (int(rng() % 801) - 400) * far,
                                  (int(rng() % 801) - 400) * far, std::uint16_t(rng() % 3000)));
    }
    const mm::core::FrameParams params = mm::core::face_params(
        face, std::uint32_t(rng() % 65536), nullptr, source_count > 2 ? std::uint32_t(rng() % 20000) : 0);
    const std::span<const mm::RgbImage* const> srcs(sources, std::size_t(source_count));
    for (const auto mode : {mm::core::Resampling::nearest, mm::core::Resampling::bilinear}) {
      const mm::RgbImage expected = synthesize_whole_frame(face, srcs, params, mode);
      for (int threads : {1, 2, 3}) {
        mm::core::SynthesisScratch scratch;
        mm::core::SynthesisOptions options;
        options.resampling = mode;
        options.threads = threads;
        mm::RgbImage out;
        mm::core::synthesize(face, srcs, params, options, scratch, out);
        if (face.blocks.empty()) continue;  // a copy of source 0, by definition
        ASSERT_EQ(out.pixels, expected.pixels)
            << "trial " << trial << ", " << w << "x" << h << ", threads " << threads;
      }
    }
  }
}
