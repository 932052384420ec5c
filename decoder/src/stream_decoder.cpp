#include "stream_decoder.h"

#include "hole_patch.h"
#include "keyframe_decoder.h"
#include "mm/bitstream/fixed_point.h"

namespace mm::dec {
namespace {

constexpr std::size_t kNodeCache = 6, kFaceCache = 3;

}  // namespace

void StreamDecoder::clear_caches() {
  nodes_.clear();
  faces_.clear();
}

const RgbImage* StreamDecoder::node_image(std::uint32_t id, std::string& error) {
  for (auto& [nid, img] : nodes_)
    if (nid == id) return &img;
  const bs::ChunkRef* chunk = records_->node(id);
  if (!chunk) return error = "node " + std::to_string(id) + " is not in the stream", nullptr;
  bs::Node node;
  if (!bs::read_node(*chunk, node, error)) return nullptr;
  RgbImage img;
  std::string why;
  if (!decode_keyframe(node.keyframe_codec, node.payload.data(), node.payload.size(), int(header().width),
                       int(header().height), img, why, threads))
    return error = bs::describe(*chunk, id) + ": " + why, nullptr;
  if (nodes_.size() >= kNodeCache) nodes_.pop_front();
  nodes_.emplace_back(id, std::move(img));
  return &nodes_.back().second;
}

const bs::Face* StreamDecoder::face(std::uint32_t id, std::string& error) {
  for (auto& [fid, f] : faces_)
    if (fid == id) return &f;
  const bs::ChunkRef* chunk = records_->face(id);
  if (!chunk) return error = "face " + std::to_string(id) + " is not in the stream", nullptr;
  bs::Face f;
  if (!bs::read_face(*chunk, header(), header().node_count, f, error)) return nullptr;
  for (int s = 0; s < f.source_count; ++s)
    if (!records_->node(f.node_ids[std::size_t(s)]))
      return error = bs::describe(*chunk, id) + ": names node " + std::to_string(f.node_ids[std::size_t(s)]) +
                     ", which is not in the stream",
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
    return error = bs::describe(*records_->face(face_id), face_id) + ": t2 must be 0 for a two-source face",
           false;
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
    return error = bs::describe(*records_->face(face_id), face_id) +
                   ": a frame's projective params do not fit the face",
           false;
  synthesize(*f, std::span<const RgbImage* const>(sources, std::size_t(f->source_count)),
             face_params(*f, t, exact, t2), options, scratch_, out);
  return true;
}

bool StreamDecoder::decode_frame(std::uint32_t index, RgbImage& out, std::string& error) {
  if (index >= header().frame_count)
    return error = "frame " + std::to_string(index) + " is past the end (" +
                   std::to_string(header().frame_count) + " frames)",
           false;
  const bs::FrameRecord* record = records_->frame(index);
  if (!record) return error = "frame " + std::to_string(index) + " has not arrived", false;
  const bs::FrameRecord& fr = *record;
  if (fr.type == bs::FrameType::node) {
    const RgbImage* img = node_image(fr.ref_id, error);
    if (!img) return false;
    out = *img;
    return true;
  }
  if (!synthesize_view(fr.ref_id, fr.t, out, error, &fr.projective, fr.t2)) return false;
  if (fr.hole_patch_count == 0) return true;
  bs::HolePatch patch;
  const bs::ChunkRef* chunk = records_->patch(index);
  if (!chunk) return error = "frame " + std::to_string(index) + ": its PTCH has not arrived", false;
  return bs::read_patch(*chunk, header(), patch, error) &&
         apply_hole_patch(patch, out, mosaic_, error, threads);
}

}  // namespace mm::dec
