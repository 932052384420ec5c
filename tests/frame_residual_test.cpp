// Frame residuals (RESD chunks, bitstream 2.2, spec.md 3.7.2 and 5.9): the
// chunk's syntax and its errors in the spec's order, the residual's
// arithmetic (codec 0 mod 256, codec 1 offset by 128 and clamped, the rest of
// the frame untouched), and encoder streams with residuals through the public
// decoder: the encoder's own measure of the stream (encoder_psnr) is what the
// decoder shows, frames without a residual are those of the stream coded
// without residuals, and joined segments (mmcat) decode as their parts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "mm/analysis/metrics.h"
#include "mm/bitstream/concatenate.h"
#include "mm/bitstream/predicted_keyframe.h"  // kVersionMinorPredictedKeyframes: version 2.2
#include "mm/bitstream/stream.h"
#include "mm/core/keyframe_decoder.h"
#include "mm/core/predicted_keyframe.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/encoder/sequence_encoder.h"
#include "mmdec/mmdec.h"
#include "decode_frames.h"
#include "museum_source.h"

namespace {

using Bytes = std::vector<std::uint8_t>;
using mm::bs::FrameResidual;

mm::bs::SequenceHeader header(std::uint32_t w, std::uint32_t h) {
  mm::bs::SequenceHeader hd;
  hd.width = w;
  hd.height = h;
  hd.frame_count = 3;
  hd.node_count = 1;
  hd.face_count = 1;
  return hd;
}

FrameResidual some_residual() {
  FrameResidual r;
  r.frame_index = 1;
  r.x = 0x01020304;
  r.y = 5;
  r.width = 6;
  r.height = 0x0A0B0C0D;
  r.residual_codec = 1;
  r.payload = {9, 8, 7, 6, 5};
  return r;
}

// A RESD chunk's payload as StreamWriter::residual writes it.
Bytes payload_of(const FrameResidual& r) {
  mm::bs::SequenceHeader hd = header(16, 16);
  mm::bs::StreamWriter w(hd);
  w.residual(r);
  const Bytes b = w.finish();
  std::size_t pos = mm::bs::kFileHeaderSize;
  while (pos + 12 <= b.size()) {
    const std::uint32_t size = std::uint32_t(b[pos]) | std::uint32_t(b[pos + 1]) << 8 |
                               std::uint32_t(b[pos + 2]) << 16 | std::uint32_t(b[pos + 3]) << 24;
    if (std::equal(b.begin() + std::ptrdiff_t(pos) + 4, b.begin() + std::ptrdiff_t(pos) + 8, "RESD"))
      return Bytes(b.begin() + std::ptrdiff_t(pos) + 8, b.begin() + std::ptrdiff_t(pos + 8 + size));
    pos += 12 + std::size_t(size);
  }
  ADD_FAILURE() << "no RESD chunk";
  return {};
}

// read_frame_residual of `payload` as a RESD chunk at offset 100 of a
// stream of w x h frames: "" or its error.
std::string read_error(const Bytes& payload, std::uint32_t w, std::uint32_t h, FrameResidual* out = nullptr) {
  mm::bs::ChunkRef c;
  std::copy_n("RESD", 4, c.type.begin());
  c.offset = 100;
  c.payload = payload.data();
  c.size = std::uint32_t(payload.size());
  FrameResidual r;
  std::string error;
  if (!mm::bs::read_frame_residual(c, header(w, h), r, error)) return error;
  if (out) *out = r;
  return "";
}

void put_u32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
}

TEST(FrameResidualSyntax, WriteThenReadGivesEveryFieldBack) {
  const FrameResidual r = some_residual();
  const Bytes p = payload_of(r);
  ASSERT_EQ(p.size(), mm::bs::kResidualHeaderSize + r.payload.size());
  EXPECT_EQ(p[4], 0x04);  // u32le
  EXPECT_EQ(p[7], 0x01);
  EXPECT_EQ(p[mm::bs::kResidualHeaderSize - 1], 1);
  // Read against a frame the region fits: 2^32 - 1 wide and tall would not
  // be a valid header, so the region is checked separately below.
  FrameResidual back;
  Bytes fits = p;
  put_u32(fits, 4, 2);   // x
  put_u32(fits, 16, 3);  // height
  ASSERT_EQ(read_error(fits, 8, 8, &back), "");
  EXPECT_EQ(back.frame_index, 1u);
  EXPECT_EQ(back.x, 2u);
  EXPECT_EQ(back.y, 5u);
  EXPECT_EQ(back.width, 6u);
  EXPECT_EQ(back.height, 3u);
  EXPECT_EQ(back.residual_codec, 1);
  EXPECT_EQ(back.payload, r.payload);
  // The fixed part alone parses (an empty payload fails when decoded).
  fits.resize(mm::bs::kResidualHeaderSize);
  ASSERT_EQ(read_error(fits, 8, 8, &back), "");
  EXPECT_TRUE(back.payload.empty());
}

TEST(FrameResidualSyntax, AStreamWithAResidualIsVersion2_2AndTheScannerFindsIt) {
  mm::bs::SequenceHeader hd = header(4, 4);
  hd.frame_count = 2;
  mm::bs::StreamWriter w(hd);
  mm::bs::Node n;
  const auto coded = mm::enc::encode_keyframe(mm::RgbImage(4, 4), {});
  n.keyframe_codec = coded.codec;
  n.payload = coded.payload;
  w.node(n);
  mm::bs::Face f;
  f.node_ids = {0, 0, 0};
  f.max_block_log2 = 2;
  w.face(f);
  w.frame(mm::bs::node_frame(0, 0));
  FrameResidual r;
  r.frame_index = 1;
  r.x = 1;
  r.y = 2;
  r.width = 3;
  r.height = 2;
  r.residual_codec = 0;
  r.payload = mm::enc::encode_keyframe(mm::RgbImage(3, 2), {}).payload;
  w.residual(r);
  mm::bs::FrameRecord fr = mm::bs::face_frame(1, 0, 32768);
  fr.hole_patch_count = mm::bs::kFrameResidual;
  w.frame(fr);
  const Bytes b = w.finish();
  EXPECT_EQ(b[8], mm::bs::kVersionMajorGeometry);
  EXPECT_EQ(b[9], mm::bs::kVersionMinorPredictedKeyframes);
  mm::bs::StreamMap map;
  std::string error;
  ASSERT_TRUE(mm::bs::scan_stream(b.data(), b.size(), map, error)) << error;
  ASSERT_EQ(map.residuals.size(), 2u);
  EXPECT_EQ(map.residuals[0].payload, nullptr);
  ASSERT_NE(map.residuals[1].payload, nullptr);
  EXPECT_EQ(map.frames[1].hole_patch_count, mm::bs::kFrameResidual);
  FrameResidual back;
  ASSERT_TRUE(mm::bs::read_frame_residual(map.residuals[1], map.header, back, error)) << error;
  EXPECT_EQ(back.payload, r.payload);
  // The residual adds nothing (a zero residual of codec 0): the frame is the
  // face's copy of node 0.
  MmdecContext* ctx = nullptr;
  MmdecSettings s;
  mmdec_default_settings(&s);
  ASSERT_EQ(mmdec_open(&ctx, b.data(), b.size(), &s), 0) << mmdec_last_error(ctx);
  MmdecPicture p;
  ASSERT_EQ(mmdec_decode_frame(ctx, 1, &p), 0) << mmdec_last_error(ctx);
  for (std::uint32_t y = 0; y < 4; ++y)
    for (std::uint32_t x = 0; x < 12; ++x) EXPECT_EQ(p.data[y * std::uint32_t(p.stride) + x], 0);
  mmdec_picture_unref(&p);
  mmdec_close(&ctx);
}

TEST(FrameResidualSyntax, EachErrorInTheSpecsOrder) {
  FrameResidual r;
  r.frame_index = 7;
  r.x = 1;
  r.y = 2;
  r.width = 3;
  r.height = 4;
  r.residual_codec = 0;
  r.payload = {1, 2, 3};
  const Bytes good = payload_of(r);
  const std::string where = "RESD #7 at offset 100: ";
  ASSERT_EQ(read_error(good, 4, 6), "");  // x + width = 4, y + height = 6: exactly the frame
  const std::string truncated = "residual header is truncated";
  for (std::size_t n : {std::size_t(0), std::size_t(3), std::size_t(4), mm::bs::kResidualHeaderSize - 1}) {
    const std::string e = read_error(Bytes(good.begin(), good.begin() + std::ptrdiff_t(n)), 4, 6);
    EXPECT_TRUE(e.size() > truncated.size() && e.ends_with(": " + truncated)) << n << " bytes: " << e;
  }
  EXPECT_EQ(read_error(Bytes(good.begin(), good.begin() + 20), 4, 6), where + "residual header is truncated");
  const auto outside = [&](std::size_t at, std::uint32_t v, std::uint32_t w = 4, std::uint32_t h = 6) {
    Bytes p = good;
    put_u32(p, at, v);
    p[mm::bs::kResidualHeaderSize - 1] = 9;  // the region is checked before the codec
    return read_error(p, w, h);
  };
  const std::string region = where + "region is outside the frame";
  EXPECT_EQ(outside(4, 2), region);            // x + width = 5 > 4
  EXPECT_EQ(outside(8, 3), region);            // y + height = 7 > 6
  EXPECT_EQ(outside(12, 0), region);           // width 0
  EXPECT_EQ(outside(16, 0), region);           // height 0
  EXPECT_EQ(outside(4, 0xFFFFFFFFu), region);  // x + width wraps to 2 in 32 bits
  EXPECT_EQ(outside(8, 0xFFFFFFFEu), region);  // y + height wraps to 2
  EXPECT_EQ(outside(12, 0xFFFFFFFFu, 16384), region);
  EXPECT_EQ(outside(4, 0, 3), where + "unknown residual codec 9");  // x 0, width 3: fits a 3-wide frame
  for (int codec : {2, 3, 255}) {
    Bytes p = good;
    p[mm::bs::kResidualHeaderSize - 1] = std::uint8_t(codec);
    EXPECT_EQ(read_error(p, 4, 6), where + "unknown residual codec " + std::to_string(codec));
  }
  Bytes one = good;
  one[mm::bs::kResidualHeaderSize - 1] = 1;
  EXPECT_EQ(read_error(one, 4, 6), "");
}

// --- The arithmetic (spec.md 5.9).

// A 260 x 258 frame and a 256 x 256 residual region at (3, 1) that together
// hold every pair (frame sample, residual sample): (x, y) in channel 0, (y,
// x) in channel 1, other pairs in channel 2.
struct AllPairs {
  static constexpr int kX = 3, kY = 1;
  mm::RgbImage frame{260, 258}, residual{256, 256};
  AllPairs() {
    for (std::size_t i = 0; i < frame.pixels.size(); ++i) frame.pixels[i] = std::uint8_t(i * 37 + 11);
    for (int y = 0; y < 256; ++y)
      for (int x = 0; x < 256; ++x) {
        std::uint8_t* p = frame.at(kX + x, kY + y);
        std::uint8_t* d = residual.at(x, y);
        p[0] = d[1] = std::uint8_t(x);
        p[1] = d[0] = std::uint8_t(y);
        p[2] = std::uint8_t(x ^ y);
        d[2] = std::uint8_t(255 - x);
      }
  }
  FrameResidual coded(std::uint8_t codec) const {
    mm::enc::KeyframeSettings ks;
    ks.lossless = codec == mm::core::kKeyframeLossless;
    ks.quality = 60;
    const mm::enc::EncodedKeyframe c = mm::enc::encode_keyframe(residual, ks);
    EXPECT_EQ(c.codec, codec);
    FrameResidual r;
    r.x = kX;
    r.y = kY;
    r.width = r.height = 256;
    r.residual_codec = codec;
    r.payload = c.payload;
    return r;
  }
};

// That `out` is `before` outside the region.
void expect_outside_unchanged(const mm::RgbImage& out, const mm::RgbImage& before, int x0, int y0, int w,
                              int h) {
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      if (x < x0 || x >= x0 + w || y < y0 || y >= y0 + h) {
        for (int c = 0; c < 3; ++c) ASSERT_EQ(out.at(x, y)[c], before.at(x, y)[c]) << x << ", " << y;
      }
}

TEST(FrameResidualArithmetic, LosslessAddsMod256InItsRegionOnly) {
  const AllPairs pairs;
  const FrameResidual r = pairs.coded(mm::core::kKeyframeLossless);
  mm::RgbImage out = pairs.frame;
  std::string error;
  ASSERT_TRUE(mm::core::add_frame_residual(r, out, error)) << error;
  std::size_t wrapped = 0;
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x)
      for (int c = 0; c < 3; ++c) {
        const int p = pairs.frame.at(AllPairs::kX + x, AllPairs::kY + y)[c], d = pairs.residual.at(x, y)[c];
        ASSERT_EQ(out.at(AllPairs::kX + x, AllPairs::kY + y)[c], (p + d) & 255)
            << x << ", " << y << ", " << c;
        wrapped += p + d > 255;
      }
  EXPECT_GT(wrapped, 60000u);
  expect_outside_unchanged(out, pairs.frame, AllPairs::kX, AllPairs::kY, 256, 256);
  // Two threads give the same.
  mm::RgbImage threaded = pairs.frame;
  ASSERT_TRUE(mm::core::add_frame_residual(r, threaded, error, 2)) << error;
  EXPECT_EQ(threaded.pixels, out.pixels);
}

TEST(FrameResidualArithmetic, Av1IsOffsetBy128AndClampedInItsRegionOnly) {
  const AllPairs pairs;
  const FrameResidual r = pairs.coded(mm::core::kKeyframeAv1);
  mm::RgbImage d;
  std::string error;
  ASSERT_TRUE(
      mm::core::decode_keyframe(r.residual_codec, r.payload.data(), r.payload.size(), 256, 256, d, error))
      << error;
  mm::RgbImage out = pairs.frame;
  ASSERT_TRUE(mm::core::add_frame_residual(r, out, error)) << error;
  std::size_t high = 0, low = 0;
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x)
      for (int c = 0; c < 3; ++c) {
        const int sum = pairs.frame.at(AllPairs::kX + x, AllPairs::kY + y)[c] + d.at(x, y)[c] - 128;
        ASSERT_EQ(out.at(AllPairs::kX + x, AllPairs::kY + y)[c], std::clamp(sum, 0, 255)) << x << ", " << y;
        high += sum > 255;
        low += sum < 0;
      }
  EXPECT_GT(high, 1000u);
  EXPECT_GT(low, 1000u);
  expect_outside_unchanged(out, pairs.frame, AllPairs::kX, AllPairs::kY, 256, 256);
}

TEST(FrameResidualArithmetic, ABrokenResidualFailsAndLeavesTheFrameAlone) {
  const mm::RgbImage before = AllPairs().frame;
  for (std::uint8_t codec : {std::uint8_t(0), std::uint8_t(1)}) {
    FrameResidual r;
    r.x = r.y = 2;
    r.width = r.height = 4;
    r.residual_codec = codec;
    r.payload = {1, 2, 3};
    mm::RgbImage out = before;
    std::string error;
    EXPECT_FALSE(mm::core::add_frame_residual(r, out, error));
    EXPECT_EQ(error.rfind("residual: ", 0), 0u) << error;
    EXPECT_EQ(out.pixels, before.pixels);
  }
  // A residual of another size than its region.
  FrameResidual r;
  r.width = r.height = 4;
  r.residual_codec = 0;
  r.payload = mm::enc::encode_keyframe(mm::RgbImage(5, 4), {}).payload;
  mm::RgbImage out = before;
  std::string error;
  EXPECT_FALSE(mm::core::add_frame_residual(r, out, error));
  EXPECT_EQ(error, "residual: lossless keyframe: zstd frame declares 60 bytes, expected 48 (4x4 x 3)");
  EXPECT_EQ(out.pixels, before.pixels);
  // A trailing byte after the zstd frame.
  r.payload = mm::enc::encode_keyframe(mm::RgbImage(4, 4), {}).payload;
  const std::size_t n = r.payload.size();
  r.payload.push_back(0);
  EXPECT_FALSE(mm::core::add_frame_residual(r, out, error));
  EXPECT_EQ(error, "residual: lossless keyframe: zstd frame is " + std::to_string(n) +
                       " bytes but the payload is " + std::to_string(n + 1) +
                       " (exactly one frame expected)");
  EXPECT_EQ(out.pixels, before.pixels);
}

// --- Encoder streams through the decoder.

// An orbit, 64x48, a keyframe every 8 frames: the in-betweens' synthesis
// leaves an error a residual pays for.
const mm::testing::MuseumSequence& orbit() {
  static const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::orbit, 30, 18, 64, 48);
  return *seq;
}

Bytes encode(const mm::enc::FrameSource& source, bool residuals, bool patches,
             mm::enc::SequenceStats& stats) {
  mm::enc::SequenceSettings s;
  s.keyint = 8;
  s.planar_geometry = true;
  s.intra_every = 1;  // intra keyframes: only the residuals differ
  s.keyframe.lossless = false;
  s.keyframe.quality = 40;
  s.hole_patches = patches;
  s.frame_residuals = residuals;
  return mm::enc::encode_sequence(source, s, stats);
}

// Every frame as the decoder shows it, or the first error.
std::vector<mm::RgbImage> decode_all(const Bytes& bytes, std::string& error, int threads = 1) {
  return mm::testing::decode_all_frames(bytes, error, threads);
}

// The RESD chunks of a stream, by frame.
std::vector<FrameResidual> residuals_of(const Bytes& bytes, std::vector<std::uint32_t>* holes = nullptr) {
  mm::bs::StreamMap map;
  std::string error;
  EXPECT_TRUE(mm::bs::scan_stream(bytes.data(), bytes.size(), map, error)) << error;
  std::vector<FrameResidual> out;
  for (const mm::bs::ChunkRef& c : map.residuals) {
    if (!c.payload) continue;
    FrameResidual r;
    EXPECT_TRUE(mm::bs::read_frame_residual(c, map.header, r, error)) << error;
    out.push_back(std::move(r));
  }
  if (holes)
    for (const mm::bs::FrameRecord& f : map.frames) holes->push_back(f.hole_patch_count);
  return out;
}

// The RGB PSNR of the whole sequence (summed squared error) of `frames`
// against `source`.
double sequence_psnr(const std::vector<mm::RgbImage>& frames, const mm::enc::FrameSource& source) {
  mm::analysis::PsnrAccumulator acc;
  mm::RgbImage truth;
  mm::DepthImage depth;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    source.load(i, truth, depth);
    acc.add(mm::analysis::psnr(frames[i], truth));
  }
  return acc.total().rgb;
}

TEST(FrameResidualStream, TheDecoderShowsWhatTheEncoderMeasured) {
  const auto source = orbit().source(0, 9);
  for (bool patches : {false, true}) {
    mm::enc::SequenceStats stats, plain_stats;
    const Bytes with = encode(source, true, patches, stats);
    const Bytes without = encode(source, false, patches, plain_stats);
    std::vector<std::uint32_t> holes;
    const std::vector<FrameResidual> rs = residuals_of(with, &holes);
    ASSERT_GT(stats.residual_frames, 0u) << "patches " << patches;
    EXPECT_EQ(rs.size(), stats.residual_frames);
    EXPECT_GT(stats.bytes_residuals, 0u);
    EXPECT_EQ(with[8], mm::bs::kVersionMajorGeometry);
    EXPECT_EQ(with[9], mm::bs::kVersionMinorPredictedKeyframes);
    for (const FrameResidual& r : rs) {
      EXPECT_EQ(r.residual_codec, mm::core::kKeyframeAv1);
      EXPECT_NE(holes.at(r.frame_index) & mm::bs::kFrameResidual, 0u);
      EXPECT_NE(r.frame_index % 8, 0u) << "a residual on a keyframe's frame";
    }
    if (patches) {
      EXPECT_GT(stats.patched_frames, 0u);
    }

    std::string error;
    const std::vector<mm::RgbImage> decoded = decode_all(with, error);
    ASSERT_EQ(error, "");
    ASSERT_EQ(decoded.size(), 9u);
    EXPECT_NEAR(sequence_psnr(decoded, source), stats.encoder_psnr, 1e-9) << "patches " << patches;
    const std::vector<mm::RgbImage> threaded = decode_all(with, error, 2);
    ASSERT_EQ(threaded.size(), decoded.size());
    for (std::size_t i = 0; i < decoded.size(); ++i) EXPECT_EQ(threaded[i].pixels, decoded[i].pixels) << i;

    // Without residuals: none sent, a smaller stream, a lower PSNR, and the
    // same frames wherever the other stream has no residual.
    EXPECT_EQ(plain_stats.residual_frames, 0u);
    EXPECT_EQ(plain_stats.bytes_residuals, 0u);
    EXPECT_TRUE(residuals_of(without).empty());
    EXPECT_LT(without.size(), with.size());
    const std::vector<mm::RgbImage> plain = decode_all(without, error);
    ASSERT_EQ(error, "");
    ASSERT_EQ(plain.size(), decoded.size());
    EXPECT_LT(sequence_psnr(plain, source), stats.encoder_psnr);
    // The encoder measures the in-betweens only when it synthesises them
    // anyway (for patches, residuals or a PSNR target): NaN otherwise.
    if (patches) {
      EXPECT_NEAR(sequence_psnr(plain, source), plain_stats.encoder_psnr, 1e-9);
    } else {
      EXPECT_TRUE(std::isnan(plain_stats.encoder_psnr)) << plain_stats.encoder_psnr;
    }
    for (std::size_t i = 0; i < decoded.size(); ++i)
      if (!(holes[i] & mm::bs::kFrameResidual)) {
        EXPECT_EQ(plain[i].pixels, decoded[i].pixels) << "frame " << i << ", patches " << patches;
      } else {
        EXPECT_NE(plain[i].pixels, decoded[i].pixels) << "frame " << i << ", patches " << patches;
      }
  }
}

TEST(FrameResidualStream, JoinedSegmentsDecodeAsTheirSegments) {
  const auto& seq = orbit();
  mm::enc::SequenceStats sa, sb;
  const Bytes a = encode(seq.source(0, 9), true, false, sa), b = encode(seq.source(9, 9), true, true, sb);
  ASSERT_GT(sa.residual_frames, 0u);
  ASSERT_GT(sb.residual_frames, 0u);
  const std::vector<const Bytes*> parts = {&a, &b, &a};
  std::vector<std::span<const std::uint8_t>> spans;
  for (const Bytes* p : parts) spans.emplace_back(*p);
  Bytes joined;
  std::string error;
  std::size_t failed = 0;
  ASSERT_TRUE(mm::bs::concatenate_streams(spans, joined, error, failed)) << error;
  EXPECT_EQ(joined[8], mm::bs::kVersionMajorGeometry);
  EXPECT_GE(joined[9], mm::bs::kVersionMinorPredictedKeyframes);

  // Each segment's residuals, moved by the frames before it, the rest of
  // each chunk as it was.
  std::vector<FrameResidual> expected_residuals;
  std::uint32_t base = 0;
  for (const Bytes* p : parts) {
    for (FrameResidual r : residuals_of(*p)) {
      r.frame_index += base;
      expected_residuals.push_back(std::move(r));
    }
    base += 9;
  }
  const std::vector<FrameResidual> joined_residuals = residuals_of(joined);
  ASSERT_EQ(joined_residuals.size(), expected_residuals.size());
  for (std::size_t i = 0; i < joined_residuals.size(); ++i) {
    const FrameResidual &j = joined_residuals[i], &e = expected_residuals[i];
    EXPECT_EQ(j.frame_index, e.frame_index);
    EXPECT_EQ(j.x, e.x);
    EXPECT_EQ(j.y, e.y);
    EXPECT_EQ(j.width, e.width);
    EXPECT_EQ(j.height, e.height);
    EXPECT_EQ(j.residual_codec, e.residual_codec);
    EXPECT_EQ(j.payload, e.payload);
  }

  std::vector<mm::RgbImage> expected;
  for (const Bytes* p : parts) {
    const std::vector<mm::RgbImage> frames = decode_all(*p, error);
    ASSERT_EQ(error, "");
    expected.insert(expected.end(), frames.begin(), frames.end());
  }
  const std::vector<mm::RgbImage> frames = decode_all(joined, error);
  ASSERT_EQ(error, "");
  ASSERT_EQ(frames.size(), expected.size());
  for (std::size_t i = 0; i < frames.size(); ++i)
    EXPECT_EQ(frames[i].pixels, expected[i].pixels) << "frame " << i;
}

}  // namespace
