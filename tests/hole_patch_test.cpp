// Sent pixels (hole patches, spec.md 3.7.1 and 5.7): the syntax round-trips
// and every malformed patch is refused by name; the decoder puts exactly the
// mosaic's tiles over the synthesised frame, clipped at the frame's edge; the
// encoder sends tiles only where they pay for themselves.
#include <gtest/gtest.h>

#include "mm/analysis/metrics.h"
#include "mm/bitstream/byte_io.h"
#include "mm/bitstream/stream.h"
#include "mm/core/hole_patch_decoder.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/encoder/sequence_encoder.h"
#include "mmdec/mmdec.h"
#include "museum_source.h"

namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr int kW = 20, kH = 12;  // not a multiple of the 8-pixel tiles: edge tiles are clipped

mm::RgbImage pattern(int w, int h, int seed) {
  mm::RgbImage img(w, h);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::uint8_t(i * 7 + std::size_t(seed));
  return img;
}

mm::bs::Node node(std::uint32_t id, std::uint32_t frame, const mm::RgbImage& img) {
  mm::bs::Node n;
  n.node_id = id;
  n.frame_index = frame;
  const auto coded = mm::enc::encode_keyframe(img, {});
  n.keyframe_codec = coded.codec;
  n.payload = coded.payload;
  return n;
}

mm::bs::HolePatch patch_of(std::uint32_t frame, std::vector<std::uint32_t> tiles,
                           const mm::RgbImage& mosaic) {
  mm::bs::HolePatch p;
  p.frame_index = frame;
  p.tile_log2 = 3;
  p.tiles = std::move(tiles);
  const auto coded = mm::enc::encode_keyframe(mosaic, {});
  p.keyframe_codec = coded.codec;
  p.payload = coded.payload;
  return p;
}

// Node 0, a face frame (t = 1/2, no blocks: a copy of node 0) and node 1;
// `between` writes what goes before the face frame's record.
Bytes stream(const std::function<void(mm::bs::StreamWriter&, mm::bs::FrameRecord&)>& between) {
  mm::bs::SequenceHeader h;
  h.width = kW;
  h.height = kH;
  h.frame_count = 3;
  h.node_count = 2;
  h.face_count = 1;
  mm::bs::StreamWriter w(h);
  w.node(node(0, 0, pattern(kW, kH, 0)));
  w.frame(mm::bs::node_frame(0, 0));
  w.node(node(1, 2, pattern(kW, kH, 99)));
  mm::bs::Face face;
  face.node_ids = {0, 1, 0};
  face.max_block_log2 = 3;
  w.face(face);
  mm::bs::FrameRecord fr = mm::bs::face_frame(1, 0, 32768);
  between(w, fr);
  w.frame(fr);
  w.frame(mm::bs::node_frame(2, 1));
  return w.finish();
}

std::string open_error(const Bytes& b) {
  mm::bs::StreamMap map;
  std::string error;
  return mm::bs::scan_stream(b.data(), b.size(), map, error) ? "" : error;
}

// Decodes frame `i`; empty with the error in `error` on failure.
Bytes decode(const Bytes& b, std::uint32_t i, std::string* error = nullptr) {
  MmdecSettings s;
  mmdec_default_settings(&s);
  MmdecContext* c = nullptr;
  Bytes out;
  if (mmdec_open(&c, b.data(), b.size(), &s) == 0) {
    MmdecPicture p;
    if (mmdec_decode_frame(c, i, &p) == 0) {
      out.assign(p.data, p.data + std::size_t(p.height) * std::size_t(p.stride));
      mmdec_picture_unref(&p);
    }
  }
  if (error) *error = mmdec_last_error(c);
  mmdec_close(&c);
  return out;
}

TEST(HolePatch, TilesReplaceTheSynthesisClippedAtTheEdge) {
  // Tiles 2 (x 16..19, clipped to 4 wide) and 3 (the second row, clipped to
  // 4 high) of the 3 x 2 grid of 8-pixel tiles.
  const mm::RgbImage mosaic = pattern(16, 8, 50);  // 2 tiles: 2 columns, 1 row
  const Bytes with = stream([&](mm::bs::StreamWriter& w, mm::bs::FrameRecord& fr) {
    w.patch(patch_of(1, {2, 3}, mosaic));
    fr.hole_patch_count = 1;
  });
  const Bytes without = stream([](mm::bs::StreamWriter&, mm::bs::FrameRecord&) {});
  EXPECT_EQ(with[9], mm::bs::kVersionMinorPatches) << "a stream with patches says version 1.1";
  EXPECT_EQ(without[9], 0) << "a stream without says 1.0";
  std::string error;
  const Bytes patched = decode(with, 1, &error), plain = decode(without, 1);
  ASSERT_FALSE(patched.empty()) << error;
  ASSERT_EQ(plain, pattern(kW, kH, 0).pixels) << "a face without blocks shows node 0";
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = (std::size_t(y) * kW + std::size_t(x)) * 3;
      int mx = -1, my = -1;
      if (x >= 16 && y < 8) mx = x - 16, my = y;    // tile 2 -> slot 0
      if (x < 8 && y >= 8) mx = 8 + x, my = y - 8;  // tile 3 -> slot 1
      const std::uint8_t* want = mx >= 0 ? mosaic.at(mx, my) : &plain[i];
      for (int c = 0; c < 3; ++c) ASSERT_EQ(patched[i + std::size_t(c)], want[c]) << x << "," << y;
    }
  // Node frames are untouched.
  EXPECT_EQ(decode(with, 0), decode(without, 0));
}

TEST(HolePatch, MalformedPatchesAreRefusedByName) {
  const mm::RgbImage mosaic = pattern(8, 8, 1);
  auto with_patch = [&](std::vector<std::uint32_t> tiles, int log2 = 3, std::uint32_t count = 1) {
    return stream([&](mm::bs::StreamWriter& w, mm::bs::FrameRecord& fr) {
      mm::bs::HolePatch p = patch_of(1, tiles, mosaic);
      p.tile_log2 = std::uint8_t(log2);
      w.patch(p);
      fr.hole_patch_count = count;
    });
  };
  std::string error;
  EXPECT_TRUE(decode(with_patch({6}), 1, &error).empty());
  EXPECT_NE(error.find("tile 0 (index 6) is outside the frame's 6 tiles"), std::string::npos) << error;
  EXPECT_TRUE(decode(with_patch({0}, 2), 1, &error).empty());
  EXPECT_NE(error.find("tile_log2 2 is outside 3..6"), std::string::npos) << error;
  EXPECT_TRUE(decode(with_patch({0}, 7), 1, &error).empty());
  EXPECT_NE(error.find("tile_log2 7"), std::string::npos) << error;
  EXPECT_TRUE(decode(with_patch({0, 1}), 1, &error).empty()) << "two tiles need a 16x8 mosaic, not 8x8";
  EXPECT_NE(error.find("hole patch of frame 1"), std::string::npos) << error;
  EXPECT_NE(open_error(with_patch({0}, 3, 4)).find("hole_patch_count must be at most 3"), std::string::npos);
  // Bit 1 claims a frame residual (RESD), which this stream does not have.
  EXPECT_NE(open_error(with_patch({0}, 3, 3)).find("hole_patch_count has bit 1 set but no RESD precedes it"),
            std::string::npos);
  EXPECT_NE(open_error(with_patch({0}, 3, 0)).find("a PTCH precedes it but hole_patch_count is 0"),
            std::string::npos);
  // A record that claims a patch that never came, and one that came late.
  EXPECT_NE(open_error(stream([](auto&, mm::bs::FrameRecord& fr) {
              fr.hole_patch_count = 1;
            })).find("no PTCH precedes it"),
            std::string::npos);
  mm::bs::SequenceHeader h;
  h.width = kW;
  h.height = kH;
  h.frame_count = 1;
  h.node_count = 1;
  mm::bs::StreamWriter w(h);
  w.node(node(0, 0, pattern(kW, kH, 0)));
  w.frame(mm::bs::node_frame(0, 0));
  w.patch(patch_of(0, {0}, mosaic));
  EXPECT_NE(open_error(w.finish()).find("comes after the record of frame 0"), std::string::npos);
}

TEST(HolePatch, ParserSizesTheTileTableOnlyAfterCheckingTheCount) {
  // A PTCH claiming 2^32 - 1 tiles in a few bytes.
  mm::bs::ByteWriter pw;
  pw.u32(1);
  pw.u8(3);
  pw.u32(0xFFFFFFFFu);
  pw.u8(0);
  const Bytes b = stream([&](mm::bs::StreamWriter& w, mm::bs::FrameRecord& fr) {
    w.record("PTCH", 1, pw.data());
    fr.hole_patch_count = 1;
  });
  std::string error;
  EXPECT_TRUE(decode(b, 1, &error).empty());
  EXPECT_NE(error.find("tile_count 4294967295 is outside 1.."), std::string::npos) << error;
}

TEST(HolePatch, MosaicIsAtMostTwiceItsTiles) {
  for (std::uint32_t n = 1; n < 5000; n += (n < 100 ? 1 : 37)) {
    const mm::core::MosaicSize m = mm::core::patch_mosaic_size(n, 3);
    const std::uint64_t slots = std::uint64_t(m.width / 8) * std::uint64_t(m.height / 8);
    EXPECT_GE(slots, n);
    EXPECT_LE(slots, 2 * std::uint64_t(n)) << n;
  }
  // The largest frame's full grid fits the 16384 limit.
  const std::uint32_t full = mm::bs::patch_tiles_across(16384, 3) * mm::bs::patch_tiles_across(16384, 3);
  const mm::core::MosaicSize m = mm::core::patch_mosaic_size(full, 3);
  EXPECT_LE(m.width, 16384);
  EXPECT_LE(m.height, 16384);
}

// The encoder: on an arc with disocclusions, patches raise the in-betweens'
// quality; a prohibitive price sends none, and so does a still scene.
struct Encoded {
  Bytes bytes;
  mm::enc::SequenceStats stats;
};
Encoded encode(const mm::testing::MuseumSequence& seq, bool patches, double lambda = 1.0, int keyint = 16) {
  mm::enc::SequenceSettings s;
  s.keyint = keyint;
  s.keyframe.lossless = false;
  s.keyframe.quality = 70;
  s.hole_patches = patches;
  s.patch_lambda = lambda;
  // The patches alone: no frame residual over them, no predicted keyframes.
  s.frame_residuals = false;
  s.intra_every = 1;
  Encoded e;
  e.bytes = mm::enc::encode_sequence(seq.source(), s, e.stats);
  return e;
}

double inbetween_psnr(const Bytes& b, const mm::testing::MuseumSequence& seq, int keyint) {
  mm::analysis::PsnrAccumulator acc;
  for (std::uint32_t i = 0; i < seq.frames.size(); ++i) {
    if (i % std::uint32_t(keyint) == 0) continue;
    mm::RgbImage img = seq.frames[i].color;
    img.pixels = decode(b, i);
    acc.add(mm::analysis::psnr(img, seq.frames[i].color));
  }
  return acc.total().rgb;
}

TEST(HolePatch, EncoderSendsTilesOnlyWhereTheyPay) {
  const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::orbit, 40, 17, 160, 96);
  const Encoded none = encode(*seq, false), some = encode(*seq, true), priced_out = encode(*seq, true, 1e6);
  EXPECT_EQ(none.stats.patched_frames, 0u);
  // Node geometry and coded frame params make both 2.1, which includes
  // 1.1's patches.
  EXPECT_EQ(none.bytes[8], mm::bs::kVersionMajorGeometry);
  EXPECT_EQ(none.bytes[9], mm::bs::kVersionMinorCodedParams);
  EXPECT_GT(some.stats.patched_frames, 0u);
  EXPECT_GT(some.stats.bytes_holes, 0u);
  EXPECT_EQ(some.bytes[8], mm::bs::kVersionMajorGeometry);
  EXPECT_EQ(some.bytes[9], mm::bs::kVersionMinorCodedParams);
  EXPECT_EQ(priced_out.stats.patched_frames, 0u);
  EXPECT_EQ(priced_out.bytes, none.bytes);
  const double p_none = inbetween_psnr(none.bytes, *seq, 16), p_some = inbetween_psnr(some.bytes, *seq, 16);
  std::printf(
      "orbit 160x96, keys 16 apart: in-betweens %.2f dB without patches, %.2f dB with %zu tiles "
      "in %zu frames (+%zu bytes)\n",
      p_none, p_some, some.stats.patch_tiles, some.stats.patched_frames,
      some.bytes.size() - none.bytes.size());
  EXPECT_GT(p_some, p_none + 0.2);
  // Patches only ever go where the fill guessed; a still camera has no holes.
  const auto still = mm::testing::render_museum_sequence(mm::scene::PathKind::still, 10, 5, 64, 48);
  EXPECT_EQ(encode(*still, true, 1.0, 4).stats.patched_frames, 0u);
}

}  // namespace
