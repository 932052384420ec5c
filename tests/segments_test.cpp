// Closed segments encoded on their own and joined (spec.md 11.8): the joined
// stream decodes to exactly the frames of its segments, and joining refuses
// segments that do not fit together, naming the one at fault.
#include <gtest/gtest.h>

#include <span>

#include "mm/analysis/stream_md5.h"
#include "mm/bitstream/concatenate.h"
#include "mm/bitstream/stream.h"
#include "mm/encoder/sequence_encoder.h"
#include "mmdec/mmdec.h"
#include "museum_source.h"

namespace {

using Bytes = std::vector<std::uint8_t>;

std::vector<Bytes> decode_all(const Bytes& stream) {
  MmdecSettings settings;
  mmdec_default_settings(&settings);
  std::vector<Bytes> frames;
  const std::string error = mm::analysis::for_each_frame(
      stream.data(), stream.size(), settings, [&](std::uint32_t, const MmdecPicture& p) {
        frames.emplace_back(p.data, p.data + std::size_t(p.height) * p.stride);
      });
  if (!error.empty()) ADD_FAILURE() << error;
  return frames;
}

Bytes encode(const mm::enc::FrameSource& source) {
  mm::enc::SequenceSettings s;
  s.adaptive_keyframes = true;
  s.keyframe.quality = 60;
  mm::enc::SequenceStats stats;
  return mm::enc::encode_sequence(source, s, stats);
}

struct Segments {
  Bytes a, b;
  Segments() {
    const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::orbit, 40, 20, 96, 64);
    a = encode(seq->source(0, 9));
    b = encode(seq->source(9, 11));
  }
};

const Segments& segments() {
  static const Segments s;
  return s;
}

bool join(const std::vector<const Bytes*>& parts, Bytes& out, std::string& error, std::size_t& failed) {
  std::vector<std::span<const std::uint8_t>> spans;
  for (const Bytes* p : parts) spans.emplace_back(*p);
  return mm::bs::concatenate_streams(spans, out, error, failed);
}

TEST(Segments, JoinedStreamDecodesToItsSegmentsFrames) {
  const Segments& s = segments();
  Bytes joined;
  std::string error;
  std::size_t failed = 0;
  ASSERT_TRUE(join({&s.a, &s.b, &s.a}, joined, error, failed)) << error;
  mm::bs::StreamMap map, map_a, map_b;
  ASSERT_TRUE(mm::bs::scan_stream(joined.data(), joined.size(), map, error)) << error;
  ASSERT_TRUE(mm::bs::scan_stream(s.a.data(), s.a.size(), map_a, error));
  ASSERT_TRUE(mm::bs::scan_stream(s.b.data(), s.b.size(), map_b, error));
  EXPECT_EQ(map.header.frame_count, 2 * map_a.header.frame_count + map_b.header.frame_count);
  EXPECT_EQ(map.header.node_count, 2 * map_a.header.node_count + map_b.header.node_count);
  EXPECT_EQ(map.header.face_count, 2 * map_a.header.face_count + map_b.header.face_count);
  ASSERT_GT(map_b.header.face_count, 0u) << "the test needs in-betweens in the second segment";

  std::vector<Bytes> expected = decode_all(s.a);
  for (Bytes& f : decode_all(s.b)) expected.push_back(std::move(f));
  for (Bytes& f : decode_all(s.a)) expected.push_back(std::move(f));
  const std::vector<Bytes> got = decode_all(joined);
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], expected[i]) << "frame " << i;
  // Keyframe and block-list payloads are copied, not re-coded: the join
  // costs only the records' framing.
  EXPECT_LT(joined.size(), 2 * s.a.size() + s.b.size());
}

TEST(Segments, MismatchedOrDamagedSegmentsAreRefusedByPosition) {
  const Segments& s = segments();
  Bytes out;
  std::string error;
  std::size_t failed = 0;
  EXPECT_FALSE(join({}, out, error, failed));
  EXPECT_EQ(failed, mm::bs::kNoSegment);

  const auto small = mm::testing::render_museum_sequence(mm::scene::PathKind::orbit, 40, 2, 48, 32);
  const Bytes other_size = encode(small->source());
  EXPECT_FALSE(join({&s.a, &other_size}, out, error, failed));
  EXPECT_EQ(failed, 1u);
  EXPECT_NE(error.find("frame size"), std::string::npos) << error;

  Bytes damaged = s.b;
  damaged[damaged.size() / 2] ^= 0x10;
  EXPECT_FALSE(join({&s.a, &s.a, &damaged}, out, error, failed));
  EXPECT_EQ(failed, 2u);
  EXPECT_NE(error.find("checksum"), std::string::npos) << error;
}

}  // namespace
