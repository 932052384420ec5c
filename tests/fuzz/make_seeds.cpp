// Seeds for the fuzz targets that take one record rather than a stream:
// every keyframe payload of a frame of at most 256 x 256 (fuzz_keyframe)
// and every block list of a frame within kMaxPixels (fuzz_block_list) in
// the given streams, each behind the parameter bytes its target reads; and
// the same records' zstd content in the clear, for the targets' plain mode;
// and every such face with its endpoints at t = 1/3 (fuzz_synthesize); and
// every GEOM payload of a frame of at most 64 x 64 behind the params of a
// view that draws it, and the same geometry as the harness's plain blocks
// (fuzz_geometry); and every predicted keyframe's payload (keyframe_codec 2)
// of a frame of at most 64 x 64, also with its lossless residual's planes in
// the clear (fuzz_predicted_keyframe), whose residuals also seed
// fuzz_keyframe; and every frame residual's RESD payload of a frame of at
// most 64 x 64, also with its lossless residual's planes in the clear
// (fuzz_frame_residual), whose residuals also seed fuzz_keyframe.
//   fuzz_make_seeds KEYFRAME_DIR BLOCK_LIST_DIR SYNTHESIZE_DIR GEOMETRY_DIR PREDICTED_DIR RESIDUAL_DIR
//   STREAM...
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "mm/bitstream/byte_io.h"
#include "mm/bitstream/predicted_keyframe.h"

namespace {

namespace fs = std::filesystem;

void write(const fs::path& path, const std::vector<std::uint8_t>& prefix, const std::uint8_t* data,
           std::size_t size) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(prefix.data()), std::streamsize(prefix.size()));
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
}

// The block list is what follows the face header (spec.md 3.6): face_id,
// source_count, node_ids, motion_model, resampling, max_block_log2, then
// with motion_model 1 source_count^2 projective params of 12 x 8 bytes.
std::size_t block_list_offset(const mm::bs::ChunkRef& c, mm::fuzz::BlockListParams& p) {
  if (c.size < 5) return 0;
  p.source_count = c.payload[4];
  const std::size_t at = 5 + 4 * std::size_t(p.source_count);
  if (p.source_count < 2 || p.source_count > 3 || c.size < at + 3) return 0;
  p.motion_model = c.payload[at];
  p.max_block_log2 = c.payload[at + 2];
  const std::size_t end =
      at + 3 + (p.motion_model == 1 ? std::size_t(p.source_count) * p.source_count * 96 : 0);
  return end <= c.size ? end : 0;
}

// The content of a zstd frame that declares its size, or nothing.
std::vector<std::uint8_t> unzstd(const std::uint8_t* data, std::size_t size) {
  const unsigned long long n = ZSTD_getFrameContentSize(data, size);
  if (n == ZSTD_CONTENTSIZE_ERROR || n == ZSTD_CONTENTSIZE_UNKNOWN || n > (1u << 26)) return {};
  std::vector<std::uint8_t> out(n);
  if (ZSTD_isError(ZSTD_decompress(out.data(), out.size(), data, size))) out.clear();
  return out;
}

// fuzz_geometry's plain form of a geometry: node_id, max_block_log2,
// precision_shift, then the quadtree walk (a flags byte per node: 1 split,
// 2 present; a present block's u16 disparity and le32 gradients).
class PlainWalk {
 public:
  PlainWalk(const mm::bs::NodeGeometry& g, std::uint32_t width, std::uint32_t height)
      : g_(g), w_(width), h_(height) {}
  std::vector<std::uint8_t> run() {
    out_.u8(g_.node_id);
    out_.u8(g_.max_block_log2);
    out_.u8(g_.precision_shift);
    const std::uint32_t root = 1u << g_.max_block_log2;
    for (std::uint32_t y = 0; y < h_; y += root)
      for (std::uint32_t x = 0; x < w_; x += root) node(x, y, g_.max_block_log2);
    return std::move(out_.data());
  }

 private:
  void node(std::uint32_t x, std::uint32_t y, int log2) {
    if (x >= w_ || y >= h_) return;
    const std::uint32_t size = 1u << log2;
    for (const mm::bs::Block& b : g_.blocks)
      if (b.x == x && b.y == y && b.size_log2 == log2) {
        out_.u8(2);
        out_.u16(b.disparity);
        out_.u32(std::uint32_t(b.gradient_x));
        out_.u32(std::uint32_t(b.gradient_y));
        return;
      }
    bool inside = false;
    for (const mm::bs::Block& b : g_.blocks)
      inside |= b.x >= x && b.x < x + size && b.y >= y && b.y < y + size;
    out_.u8(inside ? 1 : 0);
    if (!inside) return;
    const std::uint32_t half = size / 2;
    node(x, y, log2 - 1);
    node(x + half, y, log2 - 1);
    node(x, y + half, log2 - 1);
    node(x + half, y + half, log2 - 1);
  }

  const mm::bs::NodeGeometry& g_;
  std::uint32_t w_, h_;
  mm::bs::ByteWriter out_;
};

// The params of the first planar view that draws node `node`'s geometry
// (its own or blended from the face's endpoints), else the identity.
mm::bs::ProjectiveParams view_of(const mm::bs::StreamMap& map, std::uint32_t node) {
  std::string error;
  for (const mm::bs::FrameRecord& fr : map.frames) {
    if (fr.type != mm::bs::FrameType::face || fr.ref_id >= map.faces.size() || !map.faces[fr.ref_id].payload)
      continue;
    mm::bs::Face f;
    if (!mm::bs::read_face(map.faces[fr.ref_id], map.header, map.header.node_count, f, error) ||
        f.motion_model != mm::bs::kMotionModelPlanar)
      continue;
    for (int s = 0; s < f.source_count; ++s) {
      if (f.node_ids[std::size_t(s)] != node) continue;
      if (std::size_t(s) < fr.projective.size()) return fr.projective[std::size_t(s)];
      const auto& e = f.endpoints[std::size_t(s)];
      return mm::bs::blend_projective(e[0], e[1], e[2], fr.t, f.source_count == 3 ? fr.t2 : 0);
    }
  }
  return mm::bs::identity_projective();
}

void write_geometry_seeds(const fs::path& dir, const std::string& stem, const mm::bs::StreamMap& map) {
  const mm::bs::SequenceHeader& h = map.header;
  if (h.width > mm::fuzz::GeometryParams::kMaxSide || h.height > mm::fuzz::GeometryParams::kMaxSide) return;
  std::string error;
  for (std::uint32_t id = 0; id < map.geometries.size(); ++id) {
    const mm::bs::ChunkRef& c = map.geometries[id];
    mm::bs::NodeGeometry g;
    if (!c.payload || !mm::bs::read_geometry(c, h, g, error)) continue;
    mm::fuzz::GeometryParams p;
    p.width = h.width;
    p.height = h.height;
    p.node_count = std::min<std::uint32_t>(h.node_count, 256);
    p.params = view_of(map, id);
    std::vector<std::uint8_t> prefix(mm::fuzz::GeometryParams::kSize);
    p.write(prefix.data());
    write(dir / (stem + "_geom" + std::to_string(id)), prefix, c.payload, c.size);
    p.plain = true;
    p.write(prefix.data());
    const std::vector<std::uint8_t> walk = PlainWalk(g, h.width, h.height).run();
    write(dir / (stem + "_geom" + std::to_string(id) + "_plain"), prefix, walk.data(), walk.size());
  }
}

// fuzz_predicted_keyframe's parameter bytes (as fuzz_predicted_keyframe.cpp
// reads them): width - 1, height - 1 (up to 64 each), flags (bit 0 plain).
constexpr std::uint32_t kPredictedMaxSide = 64;
std::vector<std::uint8_t> predicted_prefix(std::uint32_t width, std::uint32_t height, bool plain) {
  return {std::uint8_t(width - 1), std::uint8_t(height - 1), std::uint8_t(plain ? 1 : 0)};
}

// fuzz_frame_residual's parameter bytes (as fuzz_frame_residual.cpp reads
// them): width - 1, height - 1 (up to 64 each), flags (bit 0 plain); then
// the RESD payload (plain: its 21-byte fixed part, then a lossless
// residual's planes), and the residual itself for fuzz_keyframe.
constexpr std::uint32_t kResidualMaxSide = 64;
void write_residual_seeds(const fs::path& dir, const fs::path& keyframes, const std::string& stem,
                          const mm::bs::StreamMap& map) {
  const mm::bs::SequenceHeader& h = map.header;
  if (h.width > kResidualMaxSide || h.height > kResidualMaxSide) return;
  std::string error;
  for (const mm::bs::ChunkRef& c : map.residuals) {
    mm::bs::FrameResidual r;
    if (!c.payload || !mm::bs::read_frame_residual(c, h, r, error)) continue;
    const std::string name = stem + "_resd" + std::to_string(r.frame_index);
    const std::vector<std::uint8_t> prefix = {std::uint8_t(h.width - 1), std::uint8_t(h.height - 1), 0};
    write(dir / name, prefix, c.payload, c.size);
    std::vector<std::uint8_t> kf(mm::fuzz::KeyframeParams::kSize);
    mm::fuzz::KeyframeParams{r.residual_codec, int(r.width), int(r.height)}.write(kf.data());
    write(keyframes / name, kf, r.payload.data(), r.payload.size());
    if (r.residual_codec != 0) continue;
    std::vector<std::uint8_t> plain(c.payload, c.payload + mm::bs::kResidualHeaderSize);
    const std::vector<std::uint8_t> planes = unzstd(r.payload.data(), r.payload.size());
    plain.insert(plain.end(), planes.begin(), planes.end());
    write(dir / (name + "_plain"), {std::uint8_t(h.width - 1), std::uint8_t(h.height - 1), 1}, plain.data(),
          plain.size());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 7) {
    std::fprintf(
        stderr,
        "usage: %s KEYFRAME_DIR BLOCK_LIST_DIR SYNTHESIZE_DIR GEOMETRY_DIR PREDICTED_DIR RESIDUAL_DIR "
        "STREAM...\n",
        argv[0]);
    return 2;
  }
  const fs::path keyframes = argv[1], block_lists = argv[2], views = argv[3], geometries = argv[4],
                 predicted = argv[5], frame_residuals = argv[6];
  fs::create_directories(keyframes);
  fs::create_directories(block_lists);
  fs::create_directories(views);
  fs::create_directories(geometries);
  fs::create_directories(predicted);
  fs::create_directories(frame_residuals);
  for (int i = 7; i < argc; ++i) {
    std::ifstream in(argv[i], std::ios::binary);
    const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                          std::istreambuf_iterator<char>()};
    mm::bs::StreamMap map;
    std::string error;
    if (!mm::bs::scan_stream(bytes.data(), bytes.size(), map, error)) continue;  // invalid streams: no seeds
    const std::string stem = fs::path(argv[i]).stem().string();
    const mm::bs::SequenceHeader& h = map.header;
    write_geometry_seeds(geometries, stem, map);
    write_residual_seeds(frame_residuals, keyframes, stem, map);
    for (std::uint32_t id = 0; id < map.nodes.size(); ++id) {
      mm::bs::Node node;
      if (h.width > 256 || h.height > 256 || !map.nodes[id].payload ||
          !mm::bs::read_node(map.nodes[id], node, error))
        continue;
      std::vector<std::uint8_t> prefix(mm::fuzz::KeyframeParams::kSize);
      const std::string name = stem + "_node" + std::to_string(id);
      // A predicted keyframe: its payload for fuzz_predicted_keyframe, its
      // residual (a keyframe of codec 0 or 1) for fuzz_keyframe.
      const std::uint8_t* payload = node.payload.data();
      std::size_t payload_size = node.payload.size();
      std::uint8_t codec = node.keyframe_codec;
      if (codec == mm::bs::kKeyframePredicted) {
        mm::bs::PredictedKeyframe k;
        if (!mm::bs::read_predicted_keyframe(payload, payload_size, k, error)) continue;
        if (h.width <= kPredictedMaxSide && h.height <= kPredictedMaxSide) {
          write(predicted / name, predicted_prefix(h.width, h.height, false), payload, payload_size);
          if (k.residual_codec == 0) {
            std::vector<std::uint8_t> plain(payload, payload + mm::bs::kPredictedHeaderSize);
            const std::vector<std::uint8_t> planes = unzstd(k.residual, k.residual_size);
            plain.insert(plain.end(), planes.begin(), planes.end());
            write(predicted / (name + "_plain"), predicted_prefix(h.width, h.height, true), plain.data(),
                  plain.size());
          }
        }
        payload = k.residual;
        payload_size = k.residual_size;
        codec = k.residual_codec;
      }
      mm::fuzz::KeyframeParams{codec, int(h.width), int(h.height)}.write(prefix.data());
      write(keyframes / name, prefix, payload, payload_size);
      if (codec != 0) continue;
      const std::vector<std::uint8_t> residuals = unzstd(payload, payload_size);
      mm::fuzz::KeyframeParams{0, int(h.width), int(h.height), true}.write(prefix.data());
      write(keyframes / (stem + "_node" + std::to_string(id) + "_plain"), prefix, residuals.data(),
            residuals.size());
    }
    for (std::uint32_t id = 0; id < map.faces.size(); ++id) {
      mm::fuzz::BlockListParams p;
      p.width = h.width;
      p.height = h.height;
      const std::size_t at = map.faces[id].payload ? block_list_offset(map.faces[id], p) : 0;
      if (!at || std::uint64_t(h.width) * h.height > mm::fuzz::kMaxPixels) continue;
      std::vector<std::uint8_t> prefix(mm::fuzz::BlockListParams::kSize);
      p.write(prefix.data());
      const std::uint8_t* list = map.faces[id].payload + at;
      write(block_lists / (stem + "_face" + std::to_string(id)), prefix, list, map.faces[id].size - at);
      // Plain: leb128(block_count), then the content.
      mm::bs::ByteReader r(list, map.faces[id].size - at);
      mm::bs::ByteWriter plain;
      plain.leb128(r.leb128());
      r.leb128();  // content_size
      plain.bytes(unzstd(r.position(), r.remaining()));
      p.plain = true;
      p.write(prefix.data());
      write(block_lists / (stem + "_face" + std::to_string(id) + "_plain"), prefix, plain.data().data(),
            plain.size());
      // fuzz_synthesize: the same, with resampling, t, t2 and the endpoints
      // (which end where the block list starts) in between.
      std::vector<std::uint8_t> view(prefix);
      view.resize(prefix.size() + mm::fuzz::SynthesisParams::kSize);
      const std::uint8_t* face_bytes = map.faces[id].payload;
      const std::size_t endpoints =
          p.motion_model == 1 ? std::size_t(p.source_count) * p.source_count * 96 : 0;
      mm::fuzz::SynthesisParams{face_bytes[at - endpoints - 2], 21845, p.source_count == 3 ? 21845u : 0u}
          .write(view.data() + prefix.size());
      view.insert(view.end(), face_bytes + at - endpoints, face_bytes + at);
      write(views / (stem + "_face" + std::to_string(id)), view, plain.data().data(), plain.size());
    }
  }
  return 0;
}
