// The quadtree by rate and distortion (encoder/src/quadtree.h): it splits
// where misplacing pixels would change the picture and keeps blocks whole
// where it would not, whatever the offsets' spread below the cap.
#include <gtest/gtest.h>

#include "quadtree.h"

namespace {

// A 32x32 source, one target: the left half moves 2 px, the right half 0.
mm::enc::PixelTracks step_tracks() {
  mm::enc::PixelTracks t;
  t.width = t.height = 32;
  t.targets = 1;
  const std::size_t n = 32 * 32;
  t.displacement.resize(n);
  t.valid.assign(n, 1);
  t.world.assign(n, glm::dvec4(0, 0, -1, 1));
  t.disparity.assign(n, 1.0f);
  for (std::size_t i = 0; i < n; ++i) t.displacement[i] = glm::vec2(i % 32 < 16 ? 2.0f : 0.0f, 0.0f);
  return t;
}

std::size_t blocks_with(float weight, double lambda, double max_spread = 4.0) {
  const mm::enc::PixelTracks t = step_tracks();
  const std::vector<float> w(32 * 32, weight);
  mm::enc::QuadtreeRd rd;
  rd.weight = &w;
  rd.lambda = lambda;
  rd.shown_targets = 1;
  rd.max_spread = max_spread;
  return mm::enc::quadtree_blocks(t, 1.0, 5, &rd).size();
}

TEST(QuadtreeRd, FlatPictureKeepsOneBlockHowEverTheOffsetsSpread) {
  EXPECT_EQ(blocks_with(0.0f, 10.0), 1u);
}

TEST(QuadtreeRd, TexturedPictureSplitsAtTheStepAndNoFurther) {
  // Whole: 1024 pixels 1 px off their mean (weight 100) = 102400 of error,
  // far more than 3 more blocks' bits; the two 16-wide halves are exact.
  EXPECT_EQ(blocks_with(100.0f, 10.0), 4u);
}

TEST(QuadtreeRd, ExpensiveBitsKeepTheBlockWhole) {
  EXPECT_EQ(blocks_with(100.0f, 1e4), 1u);
}

TEST(QuadtreeRd, NoBlockBeyondTheSpreadCapStaysWhole) {
  EXPECT_EQ(blocks_with(0.0f, 10.0, 0.5), 4u);
}

TEST(QuadtreeRd, MisplacementWeightIsHalfTheSquaredGradient) {
  mm::RgbImage img(3, 1);
  for (int x = 0; x < 3; ++x)
    for (int c = 0; c < 3; ++c) img.at(x, 0)[c] = std::uint8_t(10 * x);  // 10 per pixel in R, G, B
  const std::vector<float> w = mm::enc::misplacement_weight(img);
  EXPECT_FLOAT_EQ(w[1], 0.5f * 3 * 100);  // central difference: (20 - 0) / 2 = 10 per channel
  EXPECT_FLOAT_EQ(w[0], 0.5f * 3 * 100);  // one-sided at the border
}

}  // namespace
