// The conformance suite through the streaming API: every stream, sent in
// pieces of 1 byte, 7 bytes, random sizes and whole, decodes to its MD5s in
// frame_index order, as mmdec_decode_frame does; every invalid stream fails
// with exactly its error (conformance/invalid/*.error), as with mmdec_open.
//
// Where the error comes from differs, as it must: what mmdec_open refuses
// (the container and the frame records: bad_checksum, field_out_of_range,
// frame_names_unsent_node, patch_after_its_frame, patch_unclaimed,
// unknown_version, and the GEOM chunks' place in the stream:
// geometry_before_node, geometry_chunk_short, geometry_in_version_1,
// geometry_node_outside, geometry_twice) fails the mmdec_send_data that
// completes the chunk, a truncation (truncated) the end of the stream; what
// only decoding the frame finds (missing_node, offset_out_of_range,
// patch_tile_outside, too_many_blocks, motion_model_3, the planar_face_*
// streams and a GEOM chunk's content: every other geometry_* stream) fails
// mmdec_get_picture at that frame, after the frames before it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "mm/analysis/md5.h"
#include "mm/analysis/stream_md5.h"
#include "streaming_feed.h"
#include "test_files.h"

namespace {

namespace fs = std::filesystem;
using mm::testing::Bytes;
using mm::testing::Call;
const fs::path kDir = MM_CONFORMANCE_DIR;

using mm::testing::read_bytes;

// The file without its final newlines.
std::string read_text(const fs::path& p) {
  std::string s = mm::testing::read_text(p);
  while (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

std::vector<fs::path> streams_in(const char* sub) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(kDir / sub))
    if (e.path().extension() == ".mmv") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string md5_lines(const std::vector<mm::testing::OutPicture>& pictures, std::uint32_t width,
                      std::size_t pixel_bytes) {
  std::string lines;
  for (const auto& p : pictures) {
    const std::size_t row = std::size_t(width) * pixel_bytes;
    lines += mm::analysis::md5_line(mm::analysis::md5_of_rows(p.rows.data(), std::ptrdiff_t(row), row,
                                                              std::uint32_t(p.rows.size() / row)),
                                    p.frame_index);
  }
  return lines;
}

std::uint32_t width_of(const Bytes& b) {
  // SEQH's payload starts at byte 20 of the stream: its first u32 is width.
  return std::uint32_t(b[20]) | std::uint32_t(b[21]) << 8 | std::uint32_t(b[22]) << 16 |
         std::uint32_t(b[23]) << 24;
}

// 4 (R, G, B, A) for a stream with alpha: SEQH's flags (payload bytes 33..36)
// have bit 0 set; else 3.
std::size_t pixel_bytes_of(const Bytes& b) {
  return (b[20 + 33] & 1) ? 4 : 3;
}

std::vector<std::pair<std::string, mm::testing::PieceSizes>> ways(std::size_t size, std::mt19937& rng) {
  return {{"1 byte", [](std::size_t) { return std::size_t(1); }},
          {"7 bytes", [](std::size_t) { return std::size_t(7); }},
          {"random", [&rng](std::size_t) { return std::size_t(rng() % 2000 + 1); }},
          {"whole", [size](std::size_t) { return size; }}};
}

TEST(StreamingConformance, EveryStreamInPiecesMatchesItsMd5sInOrder) {
  const auto streams = streams_in("streams");
  ASSERT_GE(streams.size(), 10u);
  std::mt19937 rng(11);
  for (const fs::path& s : streams) {
    const std::string name = s.stem().string();
    const std::string expected = read_text(kDir / "md5" / (name + ".md5")) + "\n";
    const Bytes bytes = read_bytes(s);
    const auto whole = mm::testing::decode_whole(bytes);
    ASSERT_EQ(whole.error, "") << name;
    ASSERT_EQ(md5_lines(whole.pictures, width_of(bytes), pixel_bytes_of(bytes)), expected) << name;
    for (const auto& [what, sizes] : ways(bytes.size(), rng)) {
      for (int threads : {1, 2}) {
        if (threads == 2 && what != "random") continue;
        MmdecSettings settings = mm::testing::default_settings();
        settings.n_threads = threads;
        const auto streamed = mm::testing::stream_in_pieces(bytes, sizes, settings);
        EXPECT_EQ(streamed.failed, Call::none) << name << " (" << what << "): " << streamed.error;
        EXPECT_EQ(md5_lines(streamed.pictures, width_of(bytes), pixel_bytes_of(bytes)), expected)
            << name << " (" << what << ")";
      }
    }
  }
}

TEST(StreamingConformance, EveryInvalidStreamFailsWithItsErrorWhereItIsFound) {
  const auto streams = streams_in("invalid");
  ASSERT_GE(streams.size(), 7u);
  std::mt19937 rng(13);
  int at_send = 0, at_end = 0, at_decode = 0;
  for (const fs::path& s : streams) {
    const std::string name = s.stem().string();
    const std::string expected = read_text(kDir / "invalid" / (name + ".error"));
    const Bytes bytes = read_bytes(s);
    const auto whole = mm::testing::decode_whole(bytes);
    ASSERT_EQ(whole.error, expected) << name;
    const bool truncation = expected.rfind("stream is truncated", 0) == 0;
    const Call where = whole.open_failed ? (truncation ? Call::drain : Call::send) : Call::get;
    ++(where == Call::send ? at_send : where == Call::drain ? at_end : at_decode);
    for (const auto& [what, sizes] : ways(bytes.size(), rng)) {
      const auto streamed = mm::testing::stream_in_pieces(bytes, sizes);
      EXPECT_EQ(streamed.error, expected) << name << " (" << what << ")";
      EXPECT_EQ(streamed.failed, where) << name << " (" << what << ")";
      EXPECT_EQ(streamed.code, MMDEC_ERR(EBADMSG)) << name;
      if (!whole.open_failed) {
        // The frames before the one that fails, exactly.
        ASSERT_EQ(streamed.pictures.size(), whole.pictures.size()) << name << " (" << what << ")";
        for (std::size_t i = 0; i < whole.pictures.size(); ++i)
          EXPECT_TRUE(streamed.pictures[i].rows == whole.pictures[i].rows) << name << ": frame " << i;
      }
    }
  }
  EXPECT_GE(at_send, 1);
  EXPECT_GE(at_end, 1);
  EXPECT_GE(at_decode, 1);
}

}  // namespace
