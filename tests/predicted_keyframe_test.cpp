// Predicted keyframes (keyframe_codec 2, bitstream 2.2, spec.md 5.6.3): the
// payload's syntax and its errors in the spec's order, the residual's
// arithmetic, and encoder streams with predicted keyframes through the
// public decoder: node frames equal the encoder's own closed-loop
// reconstruction, seeking gives what playing in order gives, intra_every 1
// predicts nothing, and joined segments (mmcat) decode as their parts.
#include "mm/bitstream/predicted_keyframe.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "keyframe_chain.h"  // encoder/src: DecodedKeyframes, the encoder's closed loop
#include "mm/analysis/stream_md5.h"
#include "mm/bitstream/concatenate.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/bitstream/stream.h"
#include "mm/core/keyframe_decoder.h"
#include "mm/core/predicted_keyframe.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/encoder/sequence_encoder.h"
#include "mmdec/mmdec.h"
#include "museum_source.h"

namespace {

using Bytes = std::vector<std::uint8_t>;
using mm::bs::PredictedKeyframe;
using mm::bs::ProjectiveParams;

// --- Syntax.

ProjectiveParams some_params() {
  ProjectiveParams p = mm::bs::identity_projective();
  p.m[1] = -(std::int64_t(1) << 20);
  p.m[2] = std::int64_t(3) << 27;
  p.m[5] = -(std::int64_t(5) << 26);
  p.e[0] = 123456789;
  p.e[2] = -987654;
  return p;
}

bool same(const ProjectiveParams& a, const ProjectiveParams& b) {
  return std::equal(a.m, a.m + 9, b.m) && std::equal(a.e, a.e + 3, b.e);
}

// Field i of ref_params (m0..m8, e0..e2) set to v in a payload.
void put_field(Bytes& payload, int i, std::int64_t v) {
  for (int k = 0; k < 8; ++k)
    payload[4 + 8 * std::size_t(i) + std::size_t(k)] = std::uint8_t(std::uint64_t(v) >> (8 * k));
}

std::int64_t bound(int i) {
  return i >= 9 ? mm::bs::kMaxProjectiveEpipole
                : (i % 3 == 2 ? mm::bs::kMaxProjectiveShift : mm::bs::kMaxProjectiveLinear);
}

std::string parse_error(const Bytes& payload) {
  PredictedKeyframe k;
  std::string error;
  if (mm::bs::read_predicted_keyframe(payload.data(), payload.size(), k, error)) return "";
  return error;
}

TEST(PredictedKeyframeSyntax, WriteThenReadGivesEveryFieldBack) {
  const Bytes residual = {9, 8, 7, 6, 5};
  for (std::uint8_t codec : {std::uint8_t(0), std::uint8_t(1)}) {
    const Bytes p = mm::bs::write_predicted_keyframe(0x01020304, some_params(), codec, residual);
    ASSERT_EQ(p.size(), mm::bs::kPredictedHeaderSize + residual.size());
    EXPECT_EQ(p[0], 0x04);  // u32le
    EXPECT_EQ(p[3], 0x01);
    EXPECT_EQ(p[mm::bs::kPredictedHeaderSize - 1], codec);
    PredictedKeyframe k;
    std::string error;
    ASSERT_TRUE(mm::bs::read_predicted_keyframe(p.data(), p.size(), k, error)) << error;
    EXPECT_EQ(k.ref_node_id, 0x01020304u);
    EXPECT_TRUE(same(k.ref_params, some_params()));
    EXPECT_EQ(k.residual_codec, codec);
    EXPECT_EQ(k.residual, p.data() + mm::bs::kPredictedHeaderSize);  // a view into the payload
    ASSERT_EQ(k.residual_size, residual.size());
    EXPECT_TRUE(std::equal(residual.begin(), residual.end(), k.residual));
  }
  // The fixed part alone parses (an empty residual fails when decoded).
  const Bytes empty = mm::bs::write_predicted_keyframe(7, mm::bs::identity_projective(), 0, {});
  PredictedKeyframe k;
  std::string error;
  ASSERT_TRUE(mm::bs::read_predicted_keyframe(empty.data(), empty.size(), k, error)) << error;
  EXPECT_EQ(k.residual_size, 0u);
}

TEST(PredictedKeyframeSyntax, EachErrorInTheSpecsOrder) {
  const Bytes good = mm::bs::write_predicted_keyframe(1, some_params(), 1, {1, 2, 3});
  ASSERT_EQ(parse_error(good), "");
  // Shorter than the fixed part of 101 bytes.
  for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(4), mm::bs::kPredictedHeaderSize - 1})
    EXPECT_EQ(parse_error(Bytes(good.begin(), good.begin() + std::ptrdiff_t(n))),
              "predicted keyframe: payload is truncated")
        << n << " bytes";
  // Every field of ref_params at its bounds (spec.md 3.6.1) and one past.
  for (int i = 0; i < 12; ++i)
    for (int sign : {1, -1}) {
      Bytes p = good;
      put_field(p, i, sign * bound(i));
      EXPECT_EQ(parse_error(p), "") << "field " << i << " at " << sign << " x its bound";
      put_field(p, i, sign * (bound(i) + 1));
      EXPECT_EQ(parse_error(p), "predicted keyframe: reference params out of range") << "field " << i;
    }
  for (int codec : {2, 3, 255}) {
    Bytes p = good;
    p[mm::bs::kPredictedHeaderSize - 1] = std::uint8_t(codec);
    EXPECT_EQ(parse_error(p), "predicted keyframe: unknown residual codec " + std::to_string(codec));
    // The params are checked first.
    put_field(p, 0, mm::bs::kMaxProjectiveLinear + 1);
    EXPECT_EQ(parse_error(p), "predicted keyframe: reference params out of range");
  }
}

// --- The residual.

// Every pair (truth, prediction) of sample values: (x, y) in channel 0,
// (y, x) in channel 1 of a 256 x 256 picture; channel 2 other pairs.
struct AllPairs {
  mm::RgbImage truth{256, 256}, prediction{256, 256};
  AllPairs() {
    for (int y = 0; y < 256; ++y)
      for (int x = 0; x < 256; ++x) {
        std::uint8_t* t = truth.at(x, y);
        std::uint8_t* p = prediction.at(x, y);
        t[0] = p[1] = std::uint8_t(x);
        t[1] = p[0] = std::uint8_t(y);
        t[2] = std::uint8_t(x ^ y);
        p[2] = std::uint8_t(255 - x);
      }
  }
};

TEST(PredictedKeyframeResidual, LosslessIsExactForAnyTruthAndPrediction) {
  const AllPairs pairs;
  const mm::RgbImage r =
      mm::core::keyframe_residual(pairs.truth, pairs.prediction, mm::core::kKeyframeLossless);
  std::size_t wrapped = 0;
  for (std::size_t i = 0; i < r.pixels.size(); ++i) {
    const int p = pairs.prediction.pixels[i], t = pairs.truth.pixels[i];
    ASSERT_EQ(r.pixels[i], std::uint8_t((t - p) & 255)) << i;
    ASSERT_EQ(std::uint8_t(p + r.pixels[i]), t) << i;
    wrapped += p + r.pixels[i] > 255;
  }
  EXPECT_GT(wrapped, 60000u);  // every t < p: half the pairs
  // Through the codec: the keyframe is the truth exactly.
  mm::enc::KeyframeSettings ks;
  ks.lossless = true;
  const mm::enc::EncodedKeyframe coded = mm::enc::encode_keyframe(r, ks);
  ASSERT_EQ(coded.codec, mm::core::kKeyframeLossless);
  mm::RgbImage out;
  std::string error;
  ASSERT_TRUE(mm::core::add_keyframe_residual(pairs.prediction, mm::core::kKeyframeLossless,
                                              coded.payload.data(), coded.payload.size(), out, error))
      << error;
  EXPECT_EQ(out.pixels, pairs.truth.pixels);
}

TEST(PredictedKeyframeResidual, Av1IsOffsetBy128AndClamped) {
  const AllPairs pairs;
  const mm::RgbImage r = mm::core::keyframe_residual(pairs.truth, pairs.prediction, mm::core::kKeyframeAv1);
  for (std::size_t i = 0; i < r.pixels.size(); ++i)
    ASSERT_EQ(r.pixels[i], std::clamp(pairs.truth.pixels[i] - pairs.prediction.pixels[i] + 128, 0, 255)) << i;
  mm::enc::KeyframeSettings ks;
  ks.lossless = false;
  ks.quality = 60;
  const mm::enc::EncodedKeyframe coded = mm::enc::encode_keyframe(r, ks);
  ASSERT_EQ(coded.codec, mm::core::kKeyframeAv1);
  mm::RgbImage d, out;
  std::string error;
  ASSERT_TRUE(mm::core::decode_keyframe(mm::core::kKeyframeAv1, coded.payload.data(), coded.payload.size(),
                                        256, 256, d, error))
      << error;
  ASSERT_TRUE(mm::core::add_keyframe_residual(pairs.prediction, mm::core::kKeyframeAv1, coded.payload.data(),
                                              coded.payload.size(), out, error))
      << error;
  std::size_t high = 0, low = 0;
  for (std::size_t i = 0; i < out.pixels.size(); ++i) {
    const int sum = pairs.prediction.pixels[i] + d.pixels[i] - 128;
    ASSERT_EQ(out.pixels[i], std::clamp(sum, 0, 255)) << i;
    high += sum > 255;
    low += sum < 0;
  }
  EXPECT_GT(high, 0u);
  EXPECT_GT(low, 0u);
}

TEST(PredictedKeyframeResidual, ABrokenResidualFailsAndLeavesTheOutputAlone) {
  const mm::RgbImage prediction(4, 4);
  mm::RgbImage out(1, 1);
  out.pixels = {1, 2, 3};
  std::string error;
  const Bytes junk = {1, 2, 3};
  for (std::uint8_t codec : {std::uint8_t(0), std::uint8_t(1)}) {
    EXPECT_FALSE(mm::core::add_keyframe_residual(prediction, codec, junk.data(), junk.size(), out, error));
    EXPECT_EQ(error.rfind("residual: ", 0), 0u) << error;
    EXPECT_EQ(out.width, 1);
    EXPECT_EQ(out.pixels, (Bytes{1, 2, 3}));
  }
  // A residual of another size than the prediction's.
  const mm::enc::EncodedKeyframe other = mm::enc::encode_keyframe(mm::RgbImage(5, 4), {});
  EXPECT_FALSE(
      mm::core::add_keyframe_residual(prediction, 0, other.payload.data(), other.payload.size(), out, error));
  EXPECT_EQ(error, "residual: lossless keyframe: zstd frame declares 60 bytes, expected 48 (4x4 x 3)");
}

// --- Encoder streams through the decoder.

struct Decoder {
  MmdecContext* ctx = nullptr;
  int open_result = 0;
  explicit Decoder(const Bytes& bytes, int threads = 1) {
    MmdecSettings s;
    mmdec_default_settings(&s);
    s.n_threads = threads;
    open_result = mmdec_open(&ctx, bytes.data(), bytes.size(), &s);
  }
  ~Decoder() { mmdec_close(&ctx); }
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;
  // The frame's pixels (RGB, rows without padding), or empty on failure.
  Bytes frame(std::uint32_t i) {
    MmdecPicture p;
    if (mmdec_decode_frame(ctx, i, &p) < 0) return {};
    Bytes out;
    for (std::uint32_t y = 0; y < p.height; ++y) {
      const std::uint8_t* row = p.data + std::ptrdiff_t(y) * p.stride;
      out.insert(out.end(), row, row + 3 * std::size_t(p.width));
    }
    mmdec_picture_unref(&p);
    return out;
  }
  std::string md5(std::uint32_t i) {
    MmdecPicture p;
    if (mmdec_decode_frame(ctx, i, &p) < 0) return std::string("error: ") + mmdec_last_error(ctx);
    std::string m = mm::analysis::picture_md5(p);
    mmdec_picture_unref(&p);
    return m;
  }
};

// A slow orbit, 48x32: keyframes two frames apart are nearly each other's
// views, so the encoder predicts them.
const mm::testing::MuseumSequence& orbit() {
  static const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::orbit, 120, 18, 48, 32);
  return *seq;
}

Bytes encode(const mm::enc::FrameSource& source, int intra_every, bool lossless,
             mm::enc::SequenceStats* stats_out = nullptr) {
  mm::enc::SequenceSettings s;
  s.keyint = 2;
  s.planar_geometry = true;
  s.intra_every = intra_every;
  s.keyframe.lossless = lossless;
  s.keyframe.quality = 50;
  s.hole_patches = false;
  mm::enc::SequenceStats stats;
  Bytes b = mm::enc::encode_sequence(source, s, stats);
  if (stats_out) *stats_out = stats;
  return b;
}

// A stream's keyframes as coded, their geometry, each node's reference (-1:
// intra) and depth (spec.md 5.6.3).
struct Keyframes {
  mm::bs::StreamMap map;
  std::vector<mm::enc::EncodedKeyframe> coded;
  std::vector<mm::bs::NodeGeometry> geometry;
  std::vector<std::int64_t> reference;
  std::vector<int> depth;
  int max_depth = 0;
  std::size_t predicted = 0;

  explicit Keyframes(const Bytes& bytes) {
    std::string error;
    if (!mm::bs::scan_stream(bytes.data(), bytes.size(), map, error)) throw std::runtime_error(error);
    const std::size_t n = map.nodes.size();
    coded.resize(n);
    geometry.resize(n);
    reference.assign(n, -1);
    depth.assign(n, 0);
    for (std::uint32_t id = 0; id < n; ++id) {
      mm::bs::Node node;
      if (!mm::bs::read_node(map.nodes[id], node, error, map.header.alpha)) throw std::runtime_error(error);
      coded[id].codec = node.keyframe_codec;
      coded[id].payload = node.payload;
      if (id < map.geometries.size() && map.geometries[id].payload &&
          !mm::bs::read_geometry(map.geometries[id], map.header, geometry[id], error))
        throw std::runtime_error(error);
      if (node.keyframe_codec != mm::bs::kKeyframePredicted) continue;
      PredictedKeyframe k;
      if (!mm::bs::read_predicted_keyframe(node.payload.data(), node.payload.size(), k, error))
        throw std::runtime_error(error);
      reference[id] = k.ref_node_id;
      depth[id] = depth.at(k.ref_node_id) + 1;  // references precede their nodes
      max_depth = std::max(max_depth, depth[id]);
      ++predicted;
    }
  }
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line.substr(0, line.find(' ')));
  return out;
}

TEST(PredictedKeyframeStream, NodeFramesEqualTheEncodersClosedLoopBitForBit) {
  const auto& seq = orbit();
  for (bool lossless : {false, true}) {
    mm::enc::SequenceStats stats;
    const Bytes bytes = encode(seq.source(0, 9), 8, lossless, &stats);
    const Keyframes k(bytes);
    ASSERT_GT(stats.predicted_keyframes, 0u) << "lossless " << lossless;
    EXPECT_EQ(stats.predicted_keyframes, k.predicted);
    EXPECT_GE(k.max_depth, 2) << "lossless " << lossless << ": no chain of predicted keyframes";
    EXPECT_EQ(bytes[8], mm::bs::kVersionMajorGeometry);
    EXPECT_GE(bytes[9], mm::bs::kVersionMinorPredictedKeyframes);
    mm::enc::DecodedKeyframes loop(k.coded, k.geometry, int(k.map.header.width), int(k.map.header.height));
    Decoder dec(bytes);
    ASSERT_EQ(dec.open_result, 0) << mmdec_last_error(dec.ctx);
    std::size_t node_frames = 0;
    for (const mm::bs::FrameRecord& fr : k.map.frames) {
      if (fr.type != mm::bs::FrameType::node) continue;
      ++node_frames;
      const Bytes decoded = dec.frame(fr.frame_index);
      const mm::RgbImage expected = loop.get(fr.ref_id);  // a copy: get() may evict it
      EXPECT_EQ(decoded, expected.pixels)
          << "lossless " << lossless << ", node " << fr.ref_id << " (depth " << k.depth[fr.ref_id] << ")";
      if (lossless) {
        EXPECT_EQ(decoded, seq.frames[fr.frame_index].color.pixels) << "node " << fr.ref_id;
      }
    }
    EXPECT_EQ(node_frames, k.map.nodes.size());
  }
}

TEST(PredictedKeyframeStream, SeekingGivesTheMd5sOfPlayingInOrder) {
  const Bytes bytes = encode(orbit().source(0, 9), 8, false);
  ASSERT_GE(Keyframes(bytes).max_depth, 2);
  std::string error;
  const std::vector<std::string> in_order =
      lines_of(mm::analysis::stream_md5_lines(bytes.data(), bytes.size(), 1, error));
  ASSERT_EQ(error, "");
  ASSERT_EQ(in_order.size(), 9u);
  std::vector<std::uint32_t> order(in_order.size());
  std::iota(order.begin(), order.end(), 0u);
  std::mt19937 rng(17);
  for (int round = 0; round < 3; ++round) {
    std::shuffle(order.begin(), order.end(), rng);
    for (int threads : {1, 2}) {
      Decoder dec(bytes, threads);
      for (std::uint32_t i : order)
        EXPECT_EQ(dec.md5(i), in_order[i]) << "frame " << i << ", round " << round;
    }
  }
  for (std::uint32_t i = 0; i < in_order.size(); ++i) {
    Decoder alone(bytes);  // nothing decoded before: the whole chain below it
    EXPECT_EQ(alone.md5(i), in_order[i]) << "seek to frame " << i;
  }
  Decoder backwards(bytes);
  for (std::uint32_t i = std::uint32_t(in_order.size()); i-- > 0;)
    EXPECT_EQ(backwards.md5(i), in_order[i]) << "backwards, frame " << i;
}

TEST(PredictedKeyframeStream, IntraEveryBoundsTheChains) {
  const auto source = orbit().source(0, 9);
  for (int intra_every : {0, 1}) {
    mm::enc::SequenceStats stats;
    const Keyframes k(encode(source, intra_every, false, &stats));
    EXPECT_EQ(stats.predicted_keyframes, 0u) << "intra_every " << intra_every;
    for (const auto& c : k.coded)
      EXPECT_NE(c.codec, mm::bs::kKeyframePredicted) << "intra_every " << intra_every;
  }
  for (int intra_every : {2, 3}) {
    const Keyframes k(encode(source, intra_every, false));
    EXPECT_GT(k.predicted, 0u) << "intra_every " << intra_every;
    EXPECT_LE(k.max_depth, intra_every - 1) << "intra_every " << intra_every;
  }
}

TEST(PredictedKeyframeStream, JoinedSegmentsDecodeAsTheirSegments) {
  const auto& seq = orbit();
  const Bytes a = encode(seq.source(0, 9), 8, false), b = encode(seq.source(9, 9), 8, true);
  const Keyframes ka(a), kb(b);
  ASSERT_GT(ka.predicted, 0u);
  ASSERT_GT(kb.predicted, 0u);
  const std::vector<const Bytes*> parts = {&a, &b, &a};
  std::vector<std::span<const std::uint8_t>> spans;
  for (const Bytes* p : parts) spans.emplace_back(*p);
  Bytes joined;
  std::string error;
  std::size_t failed = 0;
  ASSERT_TRUE(mm::bs::concatenate_streams(spans, joined, error, failed)) << error;
  EXPECT_EQ(joined[8], mm::bs::kVersionMajorGeometry);
  EXPECT_GE(joined[9], mm::bs::kVersionMinorPredictedKeyframes);

  // Each segment's references, moved by the nodes before it.
  const Keyframes kj(joined);
  std::size_t base = 0;
  for (const Keyframes* part : {&ka, &kb, &ka}) {
    for (std::size_t id = 0; id < part->reference.size(); ++id)
      EXPECT_EQ(kj.reference[base + id],
                part->reference[id] < 0 ? -1 : part->reference[id] + std::int64_t(base))
          << "node " << base + id;
    base += part->reference.size();
  }
  ASSERT_EQ(base, kj.reference.size());

  std::vector<Bytes> expected;
  for (const Bytes* p : parts) {
    Decoder dec(*p);
    ASSERT_EQ(dec.open_result, 0) << mmdec_last_error(dec.ctx);
    for (std::uint32_t i = 0; i < 9; ++i) expected.push_back(dec.frame(i));
  }
  Decoder dec(joined);
  ASSERT_EQ(dec.open_result, 0) << mmdec_last_error(dec.ctx);
  for (std::uint32_t i = 0; i < expected.size(); ++i) {
    ASSERT_FALSE(expected[i].empty()) << "segment frame " << i;
    EXPECT_EQ(dec.frame(i), expected[i]) << "frame " << i;
  }
  // Seeking into the last segment decodes its chains from its own nodes.
  Decoder seek(joined);
  EXPECT_EQ(seek.frame(26), expected[26]);
}

}  // namespace
