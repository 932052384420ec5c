// The conformance runner (ctest -L conformance): every stream decodes to its
// MD5s with one decoder thread and with two; every invalid stream is
// rejected with exactly its error; and the suite covers every syntax element
// and decoding tool it claims to.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "mm/analysis/stream_md5.h"
#include "mm/bitstream/predicted_keyframe.h"
#include "mm/bitstream/stream.h"
#include "mm/core/frame_params.h"
#include "mm/core/synthesize.h"
#include "mmdec/mmdec.h"
#include "planar_fate.h"  // conformance/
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
    const bool version2 = bytes[8] == mm::bs::kVersionMajorGeometry;
    if (version2) seen.insert("version 2.0");
    // Node geometry (GEOM, version 2.0).
    std::vector<mm::bs::NodeGeometry> geometry(map.geometries.size());
    for (std::uint32_t id = 0; id < map.geometries.size(); ++id) {
      if (!map.geometries[id].payload) continue;
      mm::bs::NodeGeometry& g = geometry[id];
      ASSERT_TRUE(mm::bs::read_geometry(map.geometries[id], map.header, g, error)) << error;
      seen.insert("GEOM");
      if (map.header.alpha) seen.insert("alpha, GEOM");
      seen.insert("GEOM max_block_log2 " + std::to_string(g.max_block_log2));
      if (g.precision_shift > 0) seen.insert("GEOM precision_shift > 0");
      if (g.precision_shift == mm::bs::kMaxPrecisionShift) seen.insert("GEOM precision_shift 15");
      std::uint64_t area = 0;
      for (const auto& b : g.blocks) {
        const std::uint64_t size = 1u << b.size_log2;
        area += std::min<std::uint64_t>(size, map.header.width - b.x) *
                std::min<std::uint64_t>(size, map.header.height - b.y);
        seen.insert("GEOM block size " + std::to_string(size));
        if (b.size_log2 >= mm::bs::kGradientMinLog2 && (b.gradient_x || b.gradient_y))
          seen.insert("GEOM gradients coded");
        if (b.disparity == 0) seen.insert("GEOM disparity 0");
        if (b.disparity == mm::bs::kMaxDisparity) seen.insert("GEOM disparity 65535");
        if (std::abs(b.gradient_x) == mm::bs::kMaxGradient || std::abs(b.gradient_y) == mm::bs::kMaxGradient)
          seen.insert("GEOM gradient +-2^24");
      }
      if (area < std::uint64_t(map.header.width) * map.header.height) seen.insert("GEOM present_flag 0");
    }
    // Predicted keyframes (version 2.2): each one's reference, residual
    // codec and prediction (its holes from the geometry and params alone).
    std::vector<std::int64_t> reference(map.nodes.size(), -1);
    std::map<std::uint32_t, int> predicted_from;
    for (std::uint32_t id = 0; id < map.nodes.size(); ++id) {
      mm::bs::Node n;
      ASSERT_TRUE(mm::bs::read_node(map.nodes[id], n, error, map.header.alpha)) << error;
      seen.insert("keyframe codec " + std::to_string(n.keyframe_codec));
      if (map.header.alpha) seen.insert("alpha, keyframe codec " + std::to_string(n.keyframe_codec));
      if (n.keyframe_codec != mm::bs::kKeyframePredicted) continue;
      mm::bs::PredictedKeyframe p;
      ASSERT_TRUE(mm::bs::read_predicted_keyframe(n.payload.data(), n.payload.size(), p, error)) << error;
      if (bytes[8] == mm::bs::kVersionMajorGeometry && bytes[9] >= mm::bs::kVersionMinorPredictedKeyframes)
        seen.insert("version 2.2");
      seen.insert("predicted residual codec " + std::to_string(p.residual_codec));
      ASSERT_LT(p.ref_node_id, id) << s.filename() << ": a reference that does not precede its node";
      reference[id] = p.ref_node_id;
      if (p.ref_node_id + 1 != id) seen.insert("predicted from a node not the one before");
      if (++predicted_from[p.ref_node_id] == 2) seen.insert("two predicted from one reference");
      ASSERT_LT(p.ref_node_id, geometry.size()) << s.filename() << ": a reference without geometry";
      const mm::bs::NodeGeometry& g = geometry[p.ref_node_id];
      if (g.blocks.empty()) {
        seen.insert("predicted from a geometry without blocks");
        continue;
      }
      mm::bs::Face face;
      face.motion_model = mm::bs::kMotionModelPlanar;
      face.source_count = 1;
      face.max_block_log2 = 0;
      face.blocks = g.blocks;
      mm::core::FrameParams fp;
      fp.sources[0].weight = mm::bs::kWeightOne;
      fp.sources[0].projective = p.ref_params;
      mm::core::SynthesisOptions options;
      options.resampling = mm::core::Resampling::bilinear;
      mm::core::SynthesisScratch scratch;
      const mm::RgbImage ref(int(map.header.width), int(map.header.height));
      const mm::RgbImage* sources[1] = {&ref};
      mm::RgbImage out;
      const mm::core::SynthesisStats stats = mm::core::synthesize(face, sources, fp, options, scratch, out);
      if (stats.uncovered > 0) seen.insert("predicted with holes");
      if (stats.uncovered == std::size_t(map.header.width) * map.header.height)
        seen.insert("predicted with no block drawn");
    }
    for (std::size_t id = 0; id < reference.size(); ++id) {
      int depth = 0;
      for (std::int64_t r = reference[id]; r >= 0; r = reference[std::size_t(r)]) ++depth;
      if (depth >= 2) seen.insert("predicted chain depth >= 2");
      if (depth == mm::bs::kMaxPredictionDepth) seen.insert("predicted chain depth 64");
    }
    std::vector<mm::bs::Face> faces(map.faces.size());
    for (std::uint32_t id = 0; id < map.faces.size(); ++id) {
      const auto& c = map.faces[id];
      mm::bs::Face& f = faces[id];
      ASSERT_TRUE(mm::bs::read_face(c, map.header, map.header.node_count, f, error)) << error;
      seen.insert(std::to_string(f.source_count) + " sources");
      seen.insert("motion model " + std::to_string(f.motion_model));
      seen.insert("resampling " + std::to_string(f.resampling));
      if (f.motion_model == 1 && f.resampling == 0 && !f.blocks.empty())
        seen.insert("motion model 1, resampling 0");
      const bool planar = f.motion_model == mm::bs::kMotionModelPlanar;
      if (planar) {
        // Its blocks are its nodes' geometry.
        seen.insert("motion model 2, resampling " + std::to_string(f.resampling));
        seen.insert("motion model 2, " + std::to_string(f.source_count) + " sources");
        if (map.header.alpha) seen.insert("alpha, motion model 2");
        if (f.node_ids[0] == f.node_ids[1]) seen.insert("motion model 2, one node as both sources");
        for (int src = 0; src < f.source_count; ++src)
          if (f.node_ids[std::size_t(src)] < reference.size() && reference[f.node_ids[std::size_t(src)]] >= 0)
            seen.insert("motion model 2, a predicted source");
        continue;
      }
      if (f.blocks.empty()) seen.insert("face without blocks");
      if (f.blocks.empty() && map.header.alpha) seen.insert("alpha, face without blocks");
      if (f.blocks.empty() && version2) seen.insert("version 2.0, face without blocks");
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
      const mm::bs::Face& f = faces[fr.ref_id];
      if (f.motion_model != mm::bs::kMotionModelPlanar) continue;
      // A planar view: what becomes of each of its sources' blocks.
      if (fr.t == 0) seen.insert("motion model 2, t = 0");
      if (fr.t == 65536) seen.insert("motion model 2, t = 1");
      if (fr.t2 > 0) seen.insert("motion model 2, t2 > 0");
      seen.insert(fr.projective.empty() ? "motion model 2, params from the endpoints"
                                        : "motion model 2, the frame's own params");
      const mm::core::FrameParams params =
          mm::core::face_params(f, fr.t, fr.projective.empty() ? nullptr : &fr.projective, fr.t2);
      for (int src = 0; src < f.source_count; ++src) {
        const std::uint32_t node = f.node_ids[std::size_t(src)];
        ASSERT_LT(node, geometry.size()) << s.filename() << ": a planar face's node has no GEOM";
        for (const auto& b : geometry[node].blocks)
          seen.insert(std::string("planar block ") +
                      mm::conformance::fate_name(mm::conformance::planar_fate(
                          b, int(map.header.width), int(map.header.height), params.sources[src].projective)));
      }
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
    // Frame residuals (RESD, version 2.2): each one's codec and region.
    std::size_t face_frames = 0, residual_frames = 0;
    for (const auto& fr : map.frames) face_frames += fr.type == mm::bs::FrameType::face;
    for (const auto& c : map.residuals) {
      if (!c.payload) continue;
      mm::bs::FrameResidual r;
      ASSERT_TRUE(mm::bs::read_frame_residual(c, map.header, r, error)) << error;
      ++residual_frames;
      seen.insert("RESD codec " + std::to_string(r.residual_codec));
      if (map.header.alpha) seen.insert("alpha, RESD");
      if (r.x != 0 && r.y != 0) seen.insert("RESD region not at the origin");
      if (r.width == map.header.width && r.height == map.header.height)
        seen.insert("RESD of the whole frame");
      if (r.width == 1 && r.height == 1 && r.x + 1 == map.header.width && r.y + 1 == map.header.height)
        seen.insert("RESD of the bottom-right pixel");
      const std::uint32_t holes = map.frames[r.frame_index].hole_patch_count;
      if (holes == (mm::bs::kFramePatched | mm::bs::kFrameResidual)) seen.insert("RESD with a patch");
    }
    if (residual_frames > 0 && residual_frames < face_frames) seen.insert("RESD on some face frames only");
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
  // Version 2.0: node geometry and planar faces.
  for (const char* w : {"version 2.0",
                        "GEOM",
                        "alpha, GEOM",
                        "GEOM max_block_log2 0",
                        "GEOM max_block_log2 8",
                        "GEOM precision_shift > 0",
                        "GEOM precision_shift 15",
                        "GEOM present_flag 0",
                        "GEOM gradients coded",
                        "GEOM disparity 0",
                        "GEOM disparity 65535",
                        "GEOM gradient +-2^24",
                        "motion model 2",
                        "motion model 2, resampling 0",
                        "motion model 2, resampling 1",
                        "motion model 2, 2 sources",
                        "motion model 2, 3 sources",
                        "alpha, motion model 2",
                        "motion model 2, one node as both sources",
                        "version 2.0, face without blocks",
                        "motion model 2, t = 0",
                        "motion model 2, t = 1",
                        "motion model 2, t2 > 0",
                        "motion model 2, params from the endpoints",
                        "motion model 2, the frame's own params"})
    want.push_back(w);
  // Version 2.2: predicted keyframes.
  for (const char* w :
       {"version 2.2", "keyframe codec 2", "alpha, keyframe codec 2", "predicted residual codec 0",
        "predicted residual codec 1", "predicted chain depth >= 2", "predicted chain depth 64",
        "predicted from a node not the one before", "two predicted from one reference",
        "predicted from a geometry without blocks", "predicted with holes", "predicted with no block drawn",
        "motion model 2, a predicted source"})
    want.push_back(w);
  // Version 2.2: frame residuals.
  for (const char* w : {"RESD codec 0", "RESD codec 1", "alpha, RESD", "RESD region not at the origin",
                        "RESD of the whole frame", "RESD of the bottom-right pixel", "RESD with a patch",
                        "RESD on some face frames only"})
    want.push_back(w);
  for (auto fate : {mm::conformance::PlanarFate::drawn, mm::conformance::PlanarFate::drawn_clipped,
                    mm::conformance::PlanarFate::drawn_shrunk, mm::conformance::PlanarFate::behind_camera,
                    mm::conformance::PlanarFate::far_out, mm::conformance::PlanarFate::stretched,
                    mm::conformance::PlanarFate::folded, mm::conformance::PlanarFate::shrunk_too_far,
                    mm::conformance::PlanarFate::outside_frame})
    want.push_back(std::string("planar block ") + mm::conformance::fate_name(fate));
  for (int s = 1; s <= 256; s *= 2) want.push_back("block size " + std::to_string(s));
  for (int s = 1; s <= 256; s *= 2) want.push_back("GEOM block size " + std::to_string(s));
  for (const std::string& w : want) EXPECT_TRUE(seen.count(w)) << "no conformance stream has: " << w;
}

}  // namespace
