// The conformance runner (ctest -L conformance): every stream decodes to its
// MD5s with one decoder thread and with two; every invalid stream is
// rejected with exactly its error; and the suite covers every syntax element
// and decoding tool it claims to.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "mm/analysis/stream_md5.h"
#include "mm/bitstream/stream.h"
#include "mmdec/mmdec.h"
#include "test_files.h"

namespace {

namespace fs = std::filesystem;
const fs::path kDir = MM_CONFORMANCE_DIR;

using mm::testing::read_bytes;
using mm::testing::read_text;

// MD5 lines as mmdec --md5 prints them, or the first error.
std::string decode_md5s(const std::vector<std::uint8_t>& bytes, int threads, std::string& error) {
  return mm::analysis::stream_md5_lines(bytes.data(), bytes.size(), threads, error);
}

std::vector<fs::path> streams_in(const char* sub) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(kDir / sub))
    if (e.path().extension() == ".mmv") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Conformance, EveryStreamMatchesItsMd5sWithOneAndTwoThreads) {
  const auto streams = streams_in("streams");
  ASSERT_GE(streams.size(), 10u);
  for (const fs::path& s : streams) {
    const std::string name = s.stem().string();
    const std::string expected = read_text(kDir / "md5" / (name + ".md5"));
    ASSERT_FALSE(expected.empty()) << name << ": no MD5 file";
    const auto bytes = read_bytes(s);
    for (int threads : {1, 2}) {
      std::string error;
      const std::string got = decode_md5s(bytes, threads, error);
      EXPECT_EQ(error, "") << name;
      EXPECT_EQ(got, expected) << name << " with " << threads << " thread(s)";
    }
  }
}

TEST(Conformance, EveryInvalidStreamIsRejectedWithItsError) {
  const auto streams = streams_in("invalid");
  ASSERT_GE(streams.size(), 7u);
  for (const fs::path& s : streams) {
    const std::string name = s.stem().string();
    std::string expected = read_text(kDir / "invalid" / (name + ".error"));
    while (!expected.empty() && expected.back() == '\n') expected.pop_back();
    std::string error;
    decode_md5s(read_bytes(s), 1, error);
    EXPECT_EQ(error, expected) << name;
  }
}

TEST(Conformance, SuiteCoversEverySyntaxElementAndTool) {
  std::set<std::string> seen;
  for (const fs::path& s : streams_in("streams")) {
    const auto bytes = read_bytes(s);
    mm::bs::StreamMap map;
    std::string error;
    ASSERT_TRUE(mm::bs::scan_stream(bytes.data(), bytes.size(), map, error)) << error;
    if (map.header.width == 1 && map.header.height == 1) seen.insert("size 1x1");
    if (map.header.width % 2 && map.header.height % 2) seen.insert("odd size");
    if (map.header.width % 8 && map.header.width > 256) seen.insert("width no block size divides");
    if (map.header.alpha) seen.insert("alpha");
    for (const auto& c : map.nodes) {
      mm::bs::Node n;
      ASSERT_TRUE(mm::bs::read_node(c, n, error, map.header.alpha)) << error;
      seen.insert("keyframe codec " + std::to_string(n.keyframe_codec));
      if (map.header.alpha) seen.insert("alpha, keyframe codec " + std::to_string(n.keyframe_codec));
    }
    for (const auto& c : map.faces) {
      mm::bs::Face f;
      ASSERT_TRUE(mm::bs::read_face(c, map.header, map.header.node_count, f, error)) << error;
      seen.insert(std::to_string(f.source_count) + " sources");
      seen.insert("motion model " + std::to_string(f.motion_model));
      seen.insert("resampling " + std::to_string(f.resampling));
      if (f.motion_model == 1 && f.resampling == 0 && !f.blocks.empty())
        seen.insert("motion model 1, resampling 0");
      if (f.blocks.empty()) seen.insert("face without blocks");
      if (f.blocks.empty() && map.header.alpha) seen.insert("alpha, face without blocks");
      std::uint64_t source0_area = 0;
      for (const auto& b : f.blocks)
        if (b.source == 0) {
          const std::uint64_t size = 1u << b.size_log2;
          source0_area += std::min<std::uint64_t>(size, map.header.width - b.x) *
                          std::min<std::uint64_t>(size, map.header.height - b.y);
        }
      if (!f.blocks.empty() && source0_area < std::uint64_t(map.header.width) * map.header.height)
        seen.insert("absent leaves");
      for (const auto& b : f.blocks) {
        seen.insert("block size " + std::to_string(1 << b.size_log2));
        if (b.has_quadratic) seen.insert("quadratic");
        if (f.motion_model == 0 && !b.has_quadratic && (b.linear_x || b.linear_y)) seen.insert("linear");
        if (std::abs(b.linear_x) == mm::bs::kMaxCoefficient ||
            std::abs(b.quadratic_y) == mm::bs::kMaxCoefficient)
          seen.insert("largest coefficients");
      }
    }
    for (const auto& fr : map.frames) {
      if (fr.type != mm::bs::FrameType::face) continue;
      if (fr.t == 0) seen.insert("t = 0");
      if (fr.t == 65536) seen.insert("t = 1");
      if (fr.t2 > 0) seen.insert("t2 > 0");
    }
    for (const auto& c : map.patches) {
      if (!c.payload) continue;
      mm::bs::HolePatch p;
      ASSERT_TRUE(mm::bs::read_patch(c, map.header, p, error)) << error;
      seen.insert("patch tile " + std::to_string(1 << p.tile_log2));
      seen.insert("patch codec " + std::to_string(p.keyframe_codec));
      const std::uint32_t across = mm::bs::patch_tiles_across(map.header.width, p.tile_log2);
      for (std::uint32_t t : p.tiles)
        if (((t % across + 1) << p.tile_log2) > map.header.width ||
            ((t / across + 1) << p.tile_log2) > map.header.height)
          seen.insert("clipped patch tile");
    }
  }
  std::vector<std::string> want = {"size 1x1",
                                   "odd size",
                                   "width no block size divides",
                                   "keyframe codec 0",
                                   "keyframe codec 1",
                                   "2 sources",
                                   "3 sources",
                                   "motion model 0",
                                   "motion model 1",
                                   "resampling 0",
                                   "resampling 1",
                                   "motion model 1, resampling 0",
                                   "face without blocks",
                                   "quadratic",
                                   "linear",
                                   "largest coefficients",
                                   "t = 0",
                                   "t = 1",
                                   "t2 > 0",
                                   "absent leaves",
                                   "patch tile 8",
                                   "patch tile 16",
                                   "patch codec 0",
                                   "patch codec 1",
                                   "clipped patch tile",
                                   "alpha",
                                   "alpha, keyframe codec 0",
                                   "alpha, keyframe codec 1",
                                   "alpha, face without blocks"};
  for (int s = 1; s <= 256; s *= 2) want.push_back("block size " + std::to_string(s));
  for (const std::string& w : want) EXPECT_TRUE(seen.count(w)) << "no conformance stream has: " << w;
}

}  // namespace
