// The size target (mmenc --bitrate): the stream fits, and it is the best
// that fits, i.e. one step more keyframe quality would not.
#include <gtest/gtest.h>

#include "mm/encoder/sequence_encoder.h"
#include "museum_source.h"

namespace {

struct Encoded {
  std::size_t bytes = 0;
  mm::enc::SequenceStats stats;
};

Encoded encode(const mm::testing::MuseumSequence& seq, int quality, std::size_t target_bytes) {
  mm::enc::SequenceSettings s;
  s.keyint = 8;
  s.keyframe.lossless = false;
  s.keyframe.quality = quality;
  s.target_bytes = target_bytes;
  s.hole_patches = false;  // a size target sends none, so the plain encodes compared must not either
  Encoded e;
  e.bytes = mm::enc::encode_sequence(seq.source(), s, e.stats).size();
  return e;
}

TEST(RateControl, PicksTheHighestKeyframeQualityThatFits) {
  const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::dolly, 60, 17, 128, 96);
  const std::size_t low = encode(*seq, 20, 0).bytes, high = encode(*seq, 90, 0).bytes;
  ASSERT_LT(low, high);
  const std::size_t target = (low + high) / 2;
  const Encoded fit = encode(*seq, 80, target);
  EXPECT_TRUE(fit.stats.target_met);
  EXPECT_LE(fit.bytes, target);
  EXPECT_GT(fit.stats.keyframe_quality, 20);
  EXPECT_LT(fit.stats.keyframe_quality, 90);
  // The chosen quality is what a plain encode at that quality gives, and the
  // next quality up no longer fits.
  EXPECT_EQ(encode(*seq, fit.stats.keyframe_quality, 0).bytes, fit.bytes);
  EXPECT_GT(encode(*seq, fit.stats.keyframe_quality + 1, 0).bytes, target);
}

TEST(RateControl, AnUnreachableTargetIsReportedWithTheSmallestStream) {
  const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::dolly, 60, 9, 64, 48);
  const Encoded tiny = encode(*seq, 80, 100);
  EXPECT_FALSE(tiny.stats.target_met);
  EXPECT_EQ(tiny.stats.keyframe_quality, 0);
  EXPECT_EQ(tiny.bytes, encode(*seq, 0, 0).bytes);
}

TEST(RateControl, LosslessKeyframesHaveNoSizeTarget) {
  const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::dolly, 60, 2, 32, 32);
  mm::enc::SequenceSettings s;
  s.target_bytes = 1000;
  mm::enc::SequenceStats stats;
  EXPECT_THROW(mm::enc::encode_sequence(seq->source(), s, stats), std::invalid_argument);
}

}  // namespace

namespace {

std::size_t rd_keyframes(const mm::testing::MuseumSequence& seq, int quality) {
  mm::enc::SequenceSettings s;
  s.adaptive_keyframes = true;
  s.rd_keyframes = true;
  s.keyframe.lossless = false;
  s.keyframe.quality = quality;
  s.hole_patches = false;
  mm::enc::SequenceStats stats;
  mm::enc::encode_sequence(seq.source(), s, stats);
  return stats.keyframes;
}

TEST(RateDistortionKeyframes, CheaperErrorMeansFewerKeyframesAndAStillCameraNeedsOne) {
  const auto still = mm::testing::render_museum_sequence(mm::scene::PathKind::still, 10, 10, 64, 48);
  EXPECT_EQ(rd_keyframes(*still, 60), 1u);
  // A lower keyframe quality prices error lower per bit, so arcs (whose cost
  // is mostly error) win more often: never more keyframes than at a higher
  // quality.
  const auto dolly = mm::testing::render_museum_sequence(mm::scene::PathKind::dolly, 60, 17, 96, 64);
  const std::size_t low = rd_keyframes(*dolly, 10), high = rd_keyframes(*dolly, 90);
  std::printf("dolly 96x64, 17 frames: %zu keyframes at quality 10, %zu at quality 90\n", low, high);
  EXPECT_LE(low, high);
  EXPECT_LT(low, 17u);
}

}  // namespace
