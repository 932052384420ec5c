// The size target (mmenc --bitrate): the stream fits, and it is the best
// that fits, i.e. one step more keyframe quality would not. The PSNR target
// (mmenc --psnr-target alone): the stream reaches it as decoded, and one
// step less quality would not.
#include <gtest/gtest.h>
#include <mmdec/mmdec.h>

#include <algorithm>
#include <vector>

#include "mm/analysis/metrics.h"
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

// The PSNR of `bytes` decoded against the sequence (summed squared error).
double decoded_psnr(const std::vector<std::uint8_t>& bytes, const mm::testing::MuseumSequence& seq) {
  MmdecContext* ctx = nullptr;
  MmdecSettings settings;
  mmdec_default_settings(&settings);
  EXPECT_EQ(mmdec_open(&ctx, bytes.data(), bytes.size(), &settings), 0);
  mm::analysis::PsnrAccumulator acc;
  for (std::uint32_t i = 0; i < seq.frames.size(); ++i) {
    MmdecPicture p;
    EXPECT_EQ(mmdec_decode_frame(ctx, i, &p), 0) << mmdec_last_error(ctx);
    mm::RgbImage img(int(p.width), int(p.height));
    for (std::uint32_t y = 0; y < p.height; ++y)
      std::copy_n(p.data + std::ptrdiff_t(y) * p.stride, 3 * std::size_t(p.width), img.at(0, int(y)));
    mmdec_picture_unref(&p);
    acc.add(mm::analysis::psnr(img, seq.frames[i].color));
  }
  mmdec_close(&ctx);
  return acc.total().rgb;
}

TEST(RateControl, APsnrTargetGetsTheLowestQualityThatReachesItAsDecoded) {
  const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::orbit, 40, 17, 128, 96);
  mm::enc::SequenceSettings s;
  s.keyint = 8;
  s.keyframe.lossless = false;
  s.target_psnr = 33.0;
  mm::enc::SequenceStats stats;
  const auto bytes = mm::enc::encode_sequence(seq->source(), s, stats);
  ASSERT_TRUE(stats.target_met);
  // What the encoder computed is what a decoder shows.
  const double db = decoded_psnr(bytes, *seq);
  EXPECT_NEAR(db, stats.encoder_psnr, 1e-9);
  EXPECT_GE(db, 33.0);
  // One quality step less falls short: the lowest quality that reaches it.
  ASSERT_GT(stats.keyframe_quality, 0);
  s.target_psnr = 0;
  s.keyframe.quality = stats.keyframe_quality - 1;
  mm::enc::SequenceStats below;
  const auto lower = mm::enc::encode_sequence(seq->source(), s, below);
  EXPECT_LT(decoded_psnr(lower, *seq), 33.0);
  // An unreachable target is reported, with the best the encoder has.
  s.target_psnr = 99.0;
  mm::enc::SequenceStats out_of_reach;
  mm::enc::encode_sequence(seq->source(), s, out_of_reach);
  EXPECT_FALSE(out_of_reach.target_met);
  EXPECT_EQ(out_of_reach.keyframe_quality, 100);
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
