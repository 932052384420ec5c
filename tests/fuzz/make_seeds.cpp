// Seeds for the fuzz targets that take one record rather than a stream:
// every keyframe payload of a frame of at most 256 x 256 (fuzz_keyframe)
// and every block list of a frame within kMaxPixels (fuzz_block_list) in
// the given streams, each behind the parameter bytes its target reads.
//   fuzz_make_seeds KEYFRAME_DIR BLOCK_LIST_DIR STREAM...
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fuzz_util.h"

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
  const std::size_t end = at + 3 + (p.motion_model == 1 ? std::size_t(p.source_count) * p.source_count * 96 : 0);
  return end <= c.size ? end : 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s KEYFRAME_DIR BLOCK_LIST_DIR STREAM...\n", argv[0]);
    return 2;
  }
  const fs::path keyframes = argv[1], block_lists = argv[2];
  fs::create_directories(keyframes);
  fs::create_directories(block_lists);
  for (int i = 3; i < argc; ++i) {
    std::ifstream in(argv[i], std::ios::binary);
    const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    mm::bs::StreamMap map;
    std::string error;
    if (!mm::bs::scan_stream(bytes.data(), bytes.size(), map, error)) continue;  // invalid streams: no seeds
    const std::string stem = fs::path(argv[i]).stem().string();
    const mm::bs::SequenceHeader& h = map.header;
    for (std::uint32_t id = 0; id < map.nodes.size(); ++id) {
      mm::bs::Node node;
      if (h.width > 256 || h.height > 256 || !map.nodes[id].payload || !mm::bs::read_node(map.nodes[id], node, error))
        continue;
      std::vector<std::uint8_t> prefix(mm::fuzz::KeyframeParams::kSize);
      mm::fuzz::KeyframeParams{node.keyframe_codec, int(h.width), int(h.height)}.write(prefix.data());
      write(keyframes / (stem + "_node" + std::to_string(id)), prefix, node.payload.data(), node.payload.size());
    }
    for (std::uint32_t id = 0; id < map.faces.size(); ++id) {
      mm::fuzz::BlockListParams p;
      p.width = h.width;
      p.height = h.height;
      const std::size_t at = map.faces[id].payload ? block_list_offset(map.faces[id], p) : 0;
      if (!at || std::uint64_t(h.width) * h.height > mm::fuzz::kMaxPixels) continue;
      std::vector<std::uint8_t> prefix(mm::fuzz::BlockListParams::kSize);
      p.write(prefix.data());
      write(block_lists / (stem + "_face" + std::to_string(id)), prefix, map.faces[id].payload + at,
            map.faces[id].size - at);
    }
  }
  return 0;
}
