// The container and the block-list coding: round trips, and rejection of
// damaged input with a message.
#include <gtest/gtest.h>

#include <cstring>

#include "mm/bitstream/block_list.h"
#include "mm/bitstream/byte_io.h"
#include "mm/bitstream/crc32.h"
#include "mm/bitstream/stream.h"
#include "mm/encoder/arc_encoder.h"
#include "museum_arc.h"

namespace {

bool same(const mm::bs::Block& a, const mm::bs::Block& b) {
  return a.x == b.x && a.y == b.y && a.size_log2 == b.size_log2 && a.source == b.source &&
         a.has_quadratic == b.has_quadratic && a.linear_x == b.linear_x && a.linear_y == b.linear_y &&
         a.quadratic_x == b.quadratic_x && a.quadratic_y == b.quadratic_y && a.disparity == b.disparity;
}

TEST(ByteIo, Leb128AndZigzagRoundTrip) {
  mm::bs::ByteWriter w;
  const std::int64_t values[] = {0, -1, 1, -64, 63, 64, -65, 1 << 20, -(1 << 20), INT64_MAX, INT64_MIN};
  for (std::int64_t v : values) w.se(v);
  w.leb128(UINT64_MAX);
  mm::bs::ByteReader r(w.data().data(), w.size());
  for (std::int64_t v : values) EXPECT_EQ(r.se(), v);
  EXPECT_EQ(r.leb128(), UINT64_MAX);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.remaining(), 0u);
  r.u8();
  EXPECT_FALSE(r.ok()) << "reading past the end sets the sticky error";
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const char* check = "123456789";
  EXPECT_EQ(mm::bs::crc32(reinterpret_cast<const std::uint8_t*>(check), 9), 0xCBF43926u);
}

TEST(BlockList, OrbitFaceRoundTripsExactly) {
  const auto arc = mm::testing::render_museum_arc(mm::scene::PathKind::orbit, 60, 0, 8, 320, 180);
  const auto enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), {});
  const auto bytes = mm::bs::write_block_list(enc.face, 320, 180);
  mm::bs::Face back;
  back.source_count = 2;
  back.max_block_log2 = enc.face.max_block_log2;
  std::string error;
  ASSERT_TRUE(mm::bs::read_block_list(bytes.data(), bytes.size(), 320, 180, back, error)) << error;
  ASSERT_EQ(back.blocks.size(), enc.face.blocks.size());
  for (std::size_t i = 0; i < back.blocks.size(); ++i)
    ASSERT_TRUE(same(back.blocks[i], enc.face.blocks[i])) << i;
  std::printf("orbit 320x180: %zu blocks (%zu quadratic) in %zu bytes, %.2f bytes per block\n",
              enc.face.blocks.size(), enc.stats.quadratic_blocks, bytes.size(),
              double(bytes.size()) / double(enc.face.blocks.size()));
}

TEST(BlockList, EveryTruncationIsRejected) {
  mm::bs::Face f;
  f.max_block_log2 = 2;
  for (std::uint16_t y = 0; y < 8; y += 4)
    for (std::uint16_t x = 0; x < 8; x += 4)
      for (std::uint8_t s = 0; s < 2; ++s) {
        mm::bs::Block b;
        b.x = x;
        b.y = y;
        b.size_log2 = 2;
        b.source = s;
        b.linear_x = x * 3 - 7;
        b.disparity = std::uint16_t(100 + x + y);
        f.blocks.push_back(b);
      }
  const auto bytes = mm::bs::write_block_list(f, 8, 8);
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    mm::bs::Face back;
    back.max_block_log2 = 2;
    std::string error;
    EXPECT_FALSE(mm::bs::read_block_list(bytes.data(), n, 8, 8, back, error)) << "length " << n;
    EXPECT_FALSE(error.empty());
  }
}

mm::bs::SequenceHeader tiny_header() {
  mm::bs::SequenceHeader h;
  h.width = 4;
  h.height = 2;
  h.frame_count = 2;
  h.node_count = 1;
  h.face_count = 0;
  return h;
}

std::vector<std::uint8_t> tiny_stream() {
  mm::bs::StreamWriter w(tiny_header());
  mm::bs::Node n;
  n.payload = {1, 2, 3};
  w.node(n);
  for (std::uint32_t i = 0; i < 2; ++i) w.frame(mm::bs::node_frame(i, 0));
  return w.finish();
}

TEST(Stream, ScansWhatItWrote) {
  const auto bytes = tiny_stream();
  mm::bs::StreamMap map;
  std::string error;
  ASSERT_TRUE(mm::bs::scan_stream(bytes.data(), bytes.size(), map, error)) << error;
  EXPECT_EQ(map.header.width, 4u);
  EXPECT_EQ(map.frames.size(), 2u);
  mm::bs::Node n;
  ASSERT_TRUE(mm::bs::read_node(map.nodes[0], n, error)) << error;
  EXPECT_EQ(n.payload, (std::vector<std::uint8_t>{1, 2, 3}));
}

TEST(Stream, TruncationsAndBitFlipsAreReportedNeverMissed) {
  const auto bytes = tiny_stream();
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    mm::bs::StreamMap map;
    std::string error;
    EXPECT_FALSE(mm::bs::scan_stream(bytes.data(), n, map, error)) << "length " << n;
    EXPECT_FALSE(error.empty());
  }
  for (std::size_t i = 0; i < bytes.size() * 8; ++i) {
    // Byte 9 is the minor version, which a 1.x decoder accepts whatever it
    // is (minor versions only add what older decoders may skip).
    if (i / 8 == 9) continue;
    auto damaged = bytes;
    damaged[i / 8] ^= std::uint8_t(1u << (i % 8));
    mm::bs::StreamMap map;
    std::string error;
    EXPECT_FALSE(mm::bs::scan_stream(damaged.data(), damaged.size(), map, error)) << "bit " << i;
  }
}

TEST(Stream, UnknownVersionIsRejectedByName) {
  auto bytes = tiny_stream();
  bytes[8] = 3;
  mm::bs::StreamMap map;
  std::string error;
  EXPECT_FALSE(mm::bs::scan_stream(bytes.data(), bytes.size(), map, error));
  EXPECT_NE(error.find("unsupported stream version 3.0"), std::string::npos) << error;
}

}  // namespace
