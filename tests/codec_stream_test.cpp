// The whole codec through the stream and the public C API: what the core
// makes survives the bitstream bit for bit, decoding is repeatable and
// seekable, and damaged streams are reported, never crash.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "mm/analysis/metrics.h"
#include "mm/core/synthesize.h"
#include "mm/encoder/arc_encoder.h"
#include "mm/encoder/sequence_encoder.h"
#include "mmdec/mmdec.h"
#include "museum_source.h"

namespace {

using mm::testing::MuseumSequence;

struct Decoder {
  MmdecContext* ctx = nullptr;
  int open_result = 0;
  explicit Decoder(const std::vector<std::uint8_t>& bytes) {
    MmdecSettings s;
    mmdec_default_settings(&s);
    open_result = mmdec_open(&ctx, bytes.data(), bytes.size(), &s);
  }
  ~Decoder() { mmdec_close(&ctx); }
  // Empty on failure.
  std::vector<std::uint8_t> frame(std::uint32_t i) {
    MmdecPicture p;
    if (mmdec_decode_frame(ctx, i, &p) < 0) return {};
    std::vector<std::uint8_t> bytes(p.data, p.data + std::size_t(p.height) * std::size_t(p.stride));
    mmdec_picture_unref(&p);
    return bytes;
  }
};

const MuseumSequence& orbit() {
  static const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::orbit, 60, 17, 320, 180);
  return *seq;
}

std::vector<std::uint8_t> encode(const MuseumSequence& seq, bool lossless, bool planar = true) {
  mm::enc::SequenceSettings s;
  s.keyint = 8;
  s.planar_geometry = planar;
  s.keyframe.lossless = lossless;
  s.hole_patches = false;  // what the core makes, unchanged
  mm::enc::SequenceStats stats;
  return mm::enc::encode_sequence(seq.source(), s, stats);
}

TEST(CodecStream, InBetweensEqualTheCoreBitForBit) {
  const MuseumSequence& seq = orbit();
  // The per-arc faces of version 1.x, which encode_arc() makes alone.
  const auto bytes = encode(seq, true, false);
  Decoder dec(bytes);
  ASSERT_EQ(dec.open_result, 0) << mmdec_last_error(dec.ctx);
  mm::analysis::PsnrAccumulator stream_psnr, core_psnr;
  for (int key = 0; key < 16; key += 8) {
    // What the core alone gives for this arc, with the stream's settings.
    std::vector<mm::Camera> between(seq.cameras.begin() + key + 1, seq.cameras.begin() + key + 8);
    const mm::enc::SourceView a{&seq.frames[std::size_t(key)].color, &seq.frames[std::size_t(key)].depth,
                                seq.cameras[std::size_t(key)]};
    const mm::enc::SourceView b{&seq.frames[std::size_t(key + 8)].color,
                                &seq.frames[std::size_t(key + 8)].depth, seq.cameras[std::size_t(key + 8)]};
    const mm::enc::ArcEncoding arc = mm::enc::encode_arc(a, b, between, mm::enc::SequenceSettings{}.arc);
    const mm::RgbImage* sources[2] = {a.color, b.color};
    mm::core::SynthesisOptions options;
    options.resampling = mm::core::Resampling::bilinear;
    mm::core::SynthesisScratch scratch;
    for (int k = 1; k < 8; ++k) {
      mm::RgbImage core;
      const auto* exact = arc.face.motion_model == 1 ? &arc.projective[std::size_t(k - 1)] : nullptr;
      mm::core::synthesize(arc.face, sources,
                           mm::core::face_params(arc.face, arc.t[std::size_t(k - 1)], exact), options,
                           scratch, core);
      const auto decoded = dec.frame(std::uint32_t(key + k));
      ASSERT_EQ(decoded, core.pixels) << "frame " << key + k;
      mm::RgbImage img = core;
      core_psnr.add(mm::analysis::psnr(core, seq.frames[std::size_t(key + k)].color));
      img.pixels = decoded;
      stream_psnr.add(mm::analysis::psnr(img, seq.frames[std::size_t(key + k)].color));
    }
  }
  std::printf("orbit 320x180: in-betweens %.3f dB through the stream, %.3f dB from the core\n",
              stream_psnr.total().rgb, core_psnr.total().rgb);
  // Lossless keyframes decode to the originals.
  EXPECT_EQ(dec.frame(8), seq.frames[8].color.pixels);
}

TEST(CodecStream, DecodingIsRepeatableAndSeekable) {
  const auto bytes = encode(orbit(), false);
  std::vector<std::vector<std::uint8_t>> in_order;
  {
    Decoder dec(bytes);
    ASSERT_EQ(dec.open_result, 0) << mmdec_last_error(dec.ctx);
    for (std::uint32_t i = 0; i < 17; ++i) in_order.push_back(dec.frame(i));
  }
  {
    Decoder again(bytes);
    for (std::uint32_t i = 0; i < 17; ++i)
      EXPECT_EQ(again.frame(i), in_order[i]) << "second decode, frame " << i;
  }
  for (std::uint32_t k : {13u, 3u, 16u, 0u, 9u}) {
    Decoder alone(bytes);  // a fresh decoder: frame k with nothing decoded before
    EXPECT_EQ(alone.frame(k), in_order[k]) << "seek to frame " << k;
  }
  Decoder backwards(bytes);
  for (std::uint32_t i = 17; i-- > 0;) EXPECT_EQ(backwards.frame(i), in_order[i]) << "backwards, frame " << i;
}

TEST(CodecStream, EveryTruncationAndSampledBitFlipsAreReported) {
  const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::slide, 60, 5, 24, 16);
  mm::enc::SequenceSettings s;
  s.keyint = 4;
  s.keyframe.lossless = true;
  mm::enc::SequenceStats stats;
  const auto bytes = mm::enc::encode_sequence(seq->source(), s, stats);
  std::vector<std::vector<std::uint8_t>> good;
  {
    Decoder dec(bytes);
    ASSERT_EQ(dec.open_result, 0);
    for (std::uint32_t i = 0; i < 5; ++i) good.push_back(dec.frame(i));
  }
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
    Decoder dec(cut);
    EXPECT_LT(dec.open_result, 0) << "truncated to " << n << " bytes";
    EXPECT_GT(std::strlen(mmdec_last_error(dec.ctx)), 0u);
  }
  std::mt19937 rng(12345);
  std::size_t rejected = 0, decoded_correctly = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    auto damaged = bytes;
    const std::size_t bit = rng() % (damaged.size() * 8);
    damaged[bit / 8] ^= std::uint8_t(1u << (bit % 8));
    Decoder dec(damaged);
    if (dec.open_result < 0) {
      ++rejected;
      continue;
    }
    // Accepted: then every frame must decode to exactly what it was.
    for (std::uint32_t i = 0; i < 5; ++i)
      ASSERT_EQ(dec.frame(i), good[i]) << "bit " << bit << ", frame " << i;
    ++decoded_correctly;
  }
  std::printf("%zu-byte stream: %zu of 3000 single-bit flips rejected, %zu harmless (minor version byte)\n",
              bytes.size(), rejected, decoded_correctly);
  EXPECT_GT(rejected, 2900u);
}

TEST(CodecStream, AContextThatFailedToOpenDecodesNothing) {
  const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::slide, 60, 3, 16, 16);
  mm::enc::SequenceSettings s;
  s.keyint = 2;
  mm::enc::SequenceStats stats;
  const auto bytes = mm::enc::encode_sequence(seq->source(), s, stats);
  MmdecSettings settings;
  mmdec_default_settings(&settings);
  settings.max_pixels = 10;  // the 16x16 stream is over the limit
  MmdecContext* c = nullptr;
  EXPECT_LT(mmdec_open(&c, bytes.data(), bytes.size(), &settings), 0);
  ASSERT_NE(c, nullptr);
  EXPECT_NE(std::string(mmdec_last_error(c)).find("pixel limit"), std::string::npos) << mmdec_last_error(c);
  MmdecPicture p;
  EXPECT_EQ(mmdec_decode_frame(c, 0, &p), MMDEC_ERR(EINVAL));
  EXPECT_EQ(mmdec_synthesize(c, 0, 100, &p), MMDEC_ERR(EINVAL));
  MmdecStreamInfo info;
  EXPECT_EQ(mmdec_get_info(c, &info), MMDEC_ERR(EINVAL));
  mmdec_close(&c);
}

TEST(CodecStream, DamagedChunkIsNamed) {
  const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::slide, 60, 5, 24, 16);
  mm::enc::SequenceSettings s;
  s.keyint = 4;
  mm::enc::SequenceStats stats;
  auto bytes = mm::enc::encode_sequence(seq->source(), s, stats);
  bytes[bytes.size() / 2] ^= 0x10;
  Decoder dec(bytes);
  EXPECT_LT(dec.open_result, 0);
  const std::string error = mmdec_last_error(dec.ctx);
  EXPECT_NE(error.find("checksum mismatch"), std::string::npos) << error;
  EXPECT_NE(error.find("chunk at offset"), std::string::npos) << error;
}

}  // namespace

namespace {

std::size_t adaptive_keyframes(mm::scene::PathKind path, int path_frames, int frames) {
  const auto seq = mm::testing::render_museum_sequence(path, path_frames, frames, 320, 180);
  mm::enc::SequenceSettings s;
  s.adaptive_keyframes = true;
  s.keyframe.lossless = true;
  s.keyframe.zstd_level = 3;
  mm::enc::SequenceStats stats;
  const auto bytes = mm::enc::encode_sequence(seq->source(), s, stats);
  Decoder dec(bytes);  // and the stream is valid
  EXPECT_EQ(dec.open_result, 0) << mmdec_last_error(dec.ctx);
  EXPECT_EQ(dec.frame(std::uint32_t(frames - 1)), seq->frames.back().color.pixels)
      << "last frame is a keyframe";
  return stats.keyframes;
}

// A path tracer's noise: every pixel of every frame off by an independent
// amount (uniform in [-amplitude, amplitude], a fixed sequence).
void add_render_noise(mm::RgbImage& image, std::uint32_t seed, int amplitude) {
  std::uint32_t state = seed * 2654435761u + 1;
  for (std::uint8_t& v : image.pixels) {
    state = state * 1664525u + 1013904223u;
    const int noise = int((state >> 16) % std::uint32_t(2 * amplitude + 1)) - amplitude;
    v = std::uint8_t(std::clamp(int(v) + noise, 0, 255));
  }
}

// Noise caps every in-between near the noise floor, the shortest arc's too;
// the planner judges arcs by what they add to that floor, so noise alone
// calls for no keyframe. (Measured on walk 160x96: 5 keyframes with and
// without noise of +-12 levels. A 16-sample Cycles render, 32 frames at
// 320x240, went from 12 keyframes to 9 when the planner began to judge what
// arcs add to the floor.)
TEST(AdaptiveKeyframes, RenderNoiseCallsForNoKeyframes) {
  const auto clean = mm::testing::render_museum_sequence(mm::scene::PathKind::walk, 48, 24, 160, 96);
  auto noisy = std::make_shared<mm::testing::MuseumSequence>(*clean);
  for (std::size_t f = 0; f < noisy->frames.size(); ++f)
    add_render_noise(noisy->frames[f].color, std::uint32_t(f), 12);
  mm::enc::SequenceSettings s;
  s.adaptive_keyframes = true;
  s.keyframe.lossless = false;
  mm::enc::SequenceStats a, b;
  mm::enc::encode_sequence(clean->source(), s, a);
  mm::enc::encode_sequence(noisy->source(), s, b);
  std::printf("walk, 24 frames: %zu keyframes clean, %zu with noise\n", a.keyframes, b.keyframes);
  EXPECT_LE(b.keyframes, a.keyframes + 1);
}

TEST(AdaptiveKeyframes, StillCameraNeedsOneKeyframeAndFastOrbitsMore) {
  const std::size_t still = adaptive_keyframes(mm::scene::PathKind::still, 24, 24);
  const std::size_t slow = adaptive_keyframes(mm::scene::PathKind::orbit, 240, 24);
  const std::size_t fast = adaptive_keyframes(mm::scene::PathKind::orbit, 24, 24);
  std::printf("adaptive keyframes over 24 frames: still %zu, slow orbit %zu, fast orbit %zu\n", still, slow,
              fast);
  EXPECT_EQ(still, 1u);
  EXPECT_LT(slow, fast);
  EXPECT_GE(fast, 3u);
}

}  // namespace
