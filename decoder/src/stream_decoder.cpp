#include "stream_decoder.h"

#include "hole_patch.h"
#include "keyframe_decoder.h"
#include "mm/bitstream/fixed_point.h"

namespace mm::dec {
namespace {

constexpr std::size_t kNodeCache = 6, kFaceCache = 3;

}  // namespace

bool StreamDecoder::open(const std::uint8_t* data, std::size_t size, std::uint64_t max_pixels,
                         std::string& error) {
  data_.assign(data, data + size);
  if (!bs::scan_stream(data_.data(), data_.size(), map_, error)) return false;
  const std::uint64_t pixels = std::uint64_t(map_.header.width) * map_.header.height;
  if (max_pixels && pixels > max_pixels)
    return error = "frame size " + std::to_string(map_.header.width) + "x" +
                   std::to_string(map_.header.height) + " exceeds the configured pixel limit",
           false;
  return true;
}

const RgbImage* StreamDecoder::node_image(std::uint32_t id, std::string& error) {
  for (auto& [nid, img] : nodes_)
    if (nid == id) return &img;
  if (id >= map_.nodes.size() || !map_.nodes[id].payload)
    return error = "node " + std::to_string(id) + " is not in the stream", nullptr;
  bs::Node node;
  if (!bs::read_node(map_.nodes[id], node, error)) return nullptr;
  RgbImage img;
  std::string why;
  if (!decode_keyframe(node.keyframe_codec, node.payload.data(), node.payload.size(), int(map_.header.width),
                       int(map_.header.height), img, why, threads))
    return error = bs::describe(map_.nodes[id], id) + ": " + why, nullptr;
  if (nodes_.size() >= kNodeCache) nodes_.pop_front();
  nodes_.emplace_back(id, std::move(img));
  return &nodes_.back().second;
}

const bs::Face* StreamDecoder::face(std::uint32_t id, std::string& error) {
  for (auto& [fid, f] : faces_)
    if (fid == id) return &f;
  if (id >= map_.faces.size() || !map_.faces[id].payload)
    return error = "face " + std::to_string(id) + " is not in the stream", nullptr;
  bs::Face f;
  if (!bs::read_face(map_.faces[id], map_.header, map_.header.node_count, f, error)) return nullptr;
  for (int s = 0; s < f.source_count; ++s)
    if (!map_.nodes[f.node_ids[std::size_t(s)]].payload)
      return error = bs::describe(map_.faces[id], id) + ": names node " +
                     std::to_string(f.node_ids[std::size_t(s)]) + ", which is not in the stream",
             nullptr;
  if (faces_.size() >= kFaceCache) faces_.pop_front();
  faces_.emplace_back(id, std::move(f));
  return &faces_.back().second;
}

bool StreamDecoder::synthesize_view(std::uint32_t face_id, std::uint32_t t, RgbImage& out, std::string& error,
                                    const std::vector<bs::ProjectiveParams>* exact, std::uint32_t t2) {
  if (std::uint64_t(t) + t2 > bs::kTOne) return error = "t + t2 exceeds 65536", false;
  const bs::Face* f = face(face_id, error);
  if (!f) return false;
  if (f->source_count == 2 && t2 != 0)
    return error = bs::describe(map_.faces[face_id], face_id) + ": t2 must be 0 for a two-source face", false;
  const RgbImage* sources[3] = {nullptr, nullptr, nullptr};
  for (int s = 0; s < f->source_count; ++s) {
    // Decoding a node may evict another from the cache, so fetch them all
    // first and look them up again once all are in.
    if (!node_image(f->node_ids[std::size_t(s)], error)) return false;
  }
  for (int s = 0; s < f->source_count; ++s) sources[s] = node_image(f->node_ids[std::size_t(s)], error);
  SynthesisOptions options;
  options.resampling = f->resampling == 1 ? Resampling::bilinear : Resampling::nearest;
  options.threads = threads;
  if (exact && !exact->empty() && (f->motion_model != 1 || exact->size() != f->source_count))
    return error = bs::describe(map_.faces[face_id], face_id) +
                   ": a frame's projective params do not fit the face",
           false;
  synthesize(*f, std::span<const RgbImage* const>(sources, std::size_t(f->source_count)),
             face_params(*f, t, exact, t2), options, scratch_, out);
  return true;
}

bool StreamDecoder::decode_frame(std::uint32_t index, RgbImage& out, std::string& error) {
  if (index >= map_.frames.size())
    return error = "frame " + std::to_string(index) + " is past the end (" +
                   std::to_string(map_.frames.size()) + " frames)",
           false;
  const bs::FrameRecord& fr = map_.frames[index];
  if (fr.type == bs::FrameType::node) {
    const RgbImage* img = node_image(fr.ref_id, error);
    if (!img) return false;
    out = *img;
    return true;
  }
  if (!synthesize_view(fr.ref_id, fr.t, out, error, &fr.projective, fr.t2)) return false;
  if (fr.hole_patch_count == 0) return true;
  bs::HolePatch patch;
  return bs::read_patch(map_.patches[index], map_.header, patch, error) &&
         apply_hole_patch(patch, out, mosaic_, error, threads);
}

}  // namespace mm::dec
