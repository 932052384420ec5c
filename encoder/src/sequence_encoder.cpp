#include "mm/enc/sequence_encoder.h"

#include <chrono>
#include <stdexcept>

#include "mm/bitstream/stream.h"

namespace mm::enc {
namespace {

bs::NodeCamera node_camera(const Camera& c) {
  bs::NodeCamera n;
  n.fx = c.k.fx;
  n.fy = c.k.fy;
  n.cx = c.k.cx;
  n.cy = c.k.cy;
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 4; ++col) n.cam_to_world[std::size_t(r * 4 + col)] = c.cam_to_world[col][r];
  return n;
}

struct Keyframe {
  std::size_t frame = 0;
  RgbImage color;
  DepthImage depth;
  Camera camera;
};

}  // namespace

std::vector<std::size_t> keyframe_positions(std::size_t frame_count, int keyint) {
  if (keyint < 1) throw std::invalid_argument("keyint must be at least 1");
  std::vector<std::size_t> keys;
  for (std::size_t f = 0; f < frame_count; f += std::size_t(keyint)) keys.push_back(f);
  // The last frame is a keyframe too, so every frame lies between two.
  if (frame_count > 0 && keys.back() != frame_count - 1) keys.push_back(frame_count - 1);
  return keys;
}

std::vector<std::uint8_t> encode_sequence(const FrameSource& source, const SequenceSettings& settings,
                                          SequenceStats& stats, const EncodeProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  stats = SequenceStats{};
  const std::vector<std::size_t> keys = keyframe_positions(source.frame_count, settings.keyint);
  stats.frames = source.frame_count;
  stats.keyframes = keys.size();
  stats.faces = keys.size() - 1;
  stats.keyframe_indices = keys;

  bs::SequenceHeader header;
  header.width = std::uint32_t(source.width);
  header.height = std::uint32_t(source.height);
  header.frame_rate_num = settings.fps_num;
  header.frame_rate_den = settings.fps_den;
  header.frame_count = std::uint32_t(source.frame_count);
  header.node_count = std::uint32_t(keys.size());
  header.face_count = std::uint32_t(keys.size() - 1);
  bs::StreamWriter writer(header);

  auto load_key = [&](std::size_t k, Keyframe& key) {
    key.frame = keys[k];
    source.load(key.frame, key.color, key.depth);
    key.camera = source.camera(key.frame);
    bs::Node node;
    node.node_id = std::uint32_t(k);
    node.frame_index = std::uint32_t(key.frame);
    node.camera = node_camera(key.camera);
    if (source.lattice) std::tie(node.lattice_col, node.lattice_row) = source.lattice(key.frame);
    const EncodedKeyframe coded = encode_keyframe(key.color, settings.keyframe);
    node.keyframe_codec = coded.codec;
    node.payload = coded.payload;
    const std::size_t before = writer.size();
    writer.node(node);
    stats.bytes_keyframes += writer.size() - before;
    const std::size_t frame_before = writer.size();
    writer.frame(bs::node_frame(std::uint32_t(key.frame), std::uint32_t(k)));
    stats.bytes_other += writer.size() - frame_before;
    if (progress) progress(key.frame + 1, source.frame_count);
  };

  Keyframe a, b;
  load_key(0, a);
  for (std::size_t k = 1; k < keys.size(); ++k) {
    load_key(k, b);
    std::vector<Camera> inbetween;
    for (std::size_t f = a.frame + 1; f < b.frame; ++f) inbetween.push_back(source.camera(f));
    const ArcEncoding arc =
        encode_arc({&a.color, &a.depth, a.camera}, {&b.color, &b.depth, b.camera}, inbetween, settings.arc);
    bs::Face face = arc.face;
    face.face_id = std::uint32_t(k - 1);
    face.node_ids = {std::uint32_t(k - 1), std::uint32_t(k), 0};
    face.resampling = settings.bilinear ? 1 : 0;
    std::size_t before = writer.size();
    writer.face(face, settings.zstd_level);
    stats.bytes_maps += writer.size() - before;
    before = writer.size();
    for (std::size_t f = a.frame + 1; f < b.frame; ++f)
      writer.frame(bs::face_frame(
          std::uint32_t(f), face.face_id, arc.t[f - a.frame - 1],
          face.motion_model == 1 ? arc.projective[f - a.frame - 1] : std::vector<bs::ProjectiveParams>{}));
    stats.bytes_other += writer.size() - before;
    stats.blocks += arc.face.blocks.size();
    stats.block_pixels += arc.stats.pixels;
    stats.quadratic_blocks += arc.stats.quadratic_blocks;
    stats.projective_faces += arc.stats.motion_model == 1;
    stats.priority_violations += arc.stats.priority_violations;
    if (progress) progress(b.frame + 1, source.frame_count);
    std::swap(a, b);
  }
  const std::size_t before = writer.size();
  std::vector<std::uint8_t> bytes = writer.finish();
  stats.bytes_other += bytes.size() - before + bs::kFileHeaderSize;
  stats.bytes_total = bytes.size();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return bytes;
}

}  // namespace mm::enc
