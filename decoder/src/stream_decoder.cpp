#include "stream_decoder.h"

#include <algorithm>

#include "mm/bitstream/alpha_mask.h"
#include "mm/bitstream/fixed_point.h"
#include "mm/core/hole_patch_decoder.h"
#include "mm/core/keyframe_decoder.h"
#include "motion_extent.h"

namespace mm::dec {
namespace {

// Geometries: those of the nodes the last faces named (two per arc, three
// per lattice triangle), so playing a stream parses each node's GEOM once.
constexpr std::size_t kNodeCache = 6, kFaceCache = 3, kGeometryCache = 6;

}  // namespace

void StreamDecoder::clear_caches() {
  nodes_.clear();
  faces_.clear();
  geometries_.clear();
}

const bs::NodeGeometry* StreamDecoder::geometry(std::uint32_t node, const bs::ChunkRef& face_chunk,
                                                std::uint32_t face_id, std::string& error) {
  for (auto& [nid, g] : geometries_)
    if (nid == node) return &g;
  const bs::ChunkRef* chunk = records_->geometry(node);
  if (!chunk)
    return error = bs::describe(face_chunk, face_id) + ": node " + std::to_string(node) +
                   " has no geometry (GEOM)",
           nullptr;
  bs::NodeGeometry g;
  if (!bs::read_geometry(*chunk, header(), g, error)) return nullptr;
  if (geometries_.size() >= kGeometryCache) geometries_.pop_front();
  geometries_.emplace_back(node, std::move(g));
  return &geometries_.back().second;
}

const StreamDecoder::NodePicture* StreamDecoder::node_image(std::uint32_t id, std::string& error) {
  for (auto& [nid, pic] : nodes_)
    if (nid == id) return &pic;
  const bs::ChunkRef* chunk = records_->node(id);
  if (!chunk) return error = "node " + std::to_string(id) + " is not in the stream", nullptr;
  bs::Node node;
  if (!bs::read_node(*chunk, node, error, header().alpha)) return nullptr;
  NodePicture pic;
  std::string why;
  if (!core::decode_keyframe(node.keyframe_codec, node.payload.data(), node.payload.size(),
                             int(header().width), int(header().height), pic.image, why, threads))
    return error = bs::describe(*chunk, id) + ": " + why, nullptr;
  if (header().alpha && !bs::decode_alpha_mask(node.alpha.data(), node.alpha.size(), int(header().width),
                                               int(header().height), pic.alpha, why))
    return error = bs::describe(*chunk, id) + ": " + why, nullptr;
  if (nodes_.size() >= kNodeCache) nodes_.pop_front();
  nodes_.emplace_back(id, std::move(pic));
  return &nodes_.back().second;
}

void StreamDecoder::clear_transparent(RgbImage& out) const {
  for (std::size_t i = 0; i < alpha_.size(); ++i)
    if (alpha_[i] == 0) out.pixels[3 * i] = out.pixels[3 * i + 1] = out.pixels[3 * i + 2] = 0;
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
  if (f.motion_model == bs::kMotionModelPlanar && !gather_geometry(*chunk, f, error)) return nullptr;
  if (faces_.size() >= kFaceCache) faces_.pop_front();
  faces_.emplace_back(id, std::move(f));
  return &faces_.back().second;
}

bool StreamDecoder::gather_geometry(const bs::ChunkRef& face_chunk, bs::Face& f, std::string& error) {
  // A planar face draws its sources' geometry, each source's blocks in its
  // node's drawing order; the layers are independent, so source after source.
  // The faces of an arc or a lattice share their nodes, so each node's
  // geometry is parsed once and kept (geometries_).
  for (int s = 0; s < f.source_count; ++s) {
    // Copied before the next look-up, which may evict it.
    const bs::NodeGeometry* g = geometry(f.node_ids[std::size_t(s)], face_chunk, f.face_id, error);
    if (!g) return false;
    const std::size_t at = f.blocks.size();
    f.blocks.insert(f.blocks.end(), g->blocks.begin(), g->blocks.end());
    for (std::size_t i = at; i < f.blocks.size(); ++i) f.blocks[i].source = std::uint8_t(s);
  }
  return true;
}

bool StreamDecoder::motion_extent(std::uint32_t face_id, std::uint32_t ta, std::uint32_t tb, double& pixels,
                                  std::string& error) {
  if (ta > bs::kTOne || tb > bs::kTOne) return error = "t exceeds 65536", false;
  const bs::Face* f = face(face_id, error);
  if (!f) return false;
  // Four steps follow a curved trajectory closely enough for a sample count.
  pixels = largest_block_path(*f, int(header().width), int(header().height), ta, tb, 4);
  return true;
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
  const NodePicture* first = nullptr;
  for (int s = 0; s < f->source_count; ++s) {
    // Decoding a node may evict another from the cache, so fetch them all
    // first and look them up again once all are in.
    if (!node_image(f->node_ids[std::size_t(s)], error)) return false;
  }
  for (int s = 0; s < f->source_count; ++s) {
    const NodePicture* pic = node_image(f->node_ids[std::size_t(s)], error);
    sources[s] = &pic->image;
    if (s == 0) first = pic;
  }
  core::SynthesisOptions options;
  options.resampling = f->resampling == 1 ? core::Resampling::bilinear : core::Resampling::nearest;
  options.threads = threads;
  options.fill = !header().alpha;  // a sprite's holes stay transparent (spec.md 5.8)
  if (exact && !exact->empty() &&
      (!bs::uses_projective_params(f->motion_model) || exact->size() != f->source_count))
    return error = bs::describe(*records_->face(face_id), face_id) +
                   ": a frame's projective params do not fit the face",
           false;
  const core::SynthesisStats stats =
      synthesize(*f, std::span<const RgbImage* const>(sources, std::size_t(f->source_count)),
                 core::face_params(*f, t, exact, t2), options, scratch_, out);
  alpha_.clear();
  if (header().alpha) {
    // Alpha is coverage: 255 where a block reached the pixel; a face
    // without blocks shows its first source, alpha included.
    if (stats.copied) {
      alpha_ = first->alpha;
    } else {
      const std::vector<std::uint8_t>& covered = scratch_.canvas.coverage();
      alpha_.resize(covered.size());
      for (std::size_t i = 0; i < covered.size(); ++i) alpha_[i] = covered[i] ? 255 : 0;
    }
    clear_transparent(out);
  }
  return true;
}

bool StreamDecoder::synthesize_camera(const ViewCamera& camera,
                                      const std::function<bool(std::uint32_t)>& usable, RgbImage& out,
                                      CameraPlacement& where, std::string& error) {
  const auto node = [&](std::uint32_t id) -> std::optional<ViewCamera> {
    const bs::ChunkRef* chunk = id < header().node_count ? records_->node(id) : nullptr;
    return chunk ? node_camera(*chunk) : std::nullopt;
  };
  std::vector<FaceCameras> faces;
  for (std::uint32_t id = 0; id < header().face_count; ++id) {
    const bs::ChunkRef* chunk = records_->face(id);
    if (!chunk || !usable(id)) continue;
    if (std::optional<FaceCameras> f = face_cameras(*chunk, node)) faces.push_back(std::move(*f));
  }
  if (!place_camera(camera, faces, where, error)) return false;
  // A node's own camera sees the node itself, as its frame does.
  const FaceCameras& f = *std::find_if(faces.begin(), faces.end(),
                                       [&](const FaceCameras& x) { return x.face_id == where.face_id; });
  const std::uint32_t weight[3] = {bs::kTOne - where.t - where.t2, where.t, where.t2};
  for (int s = 0; s < f.source_count; ++s)
    if (weight[s] == bs::kTOne && same_camera(camera, f.nodes[std::size_t(s)])) {
      const NodePicture* pic = node_image(f.node_ids[std::size_t(s)], error);
      if (!pic) return false;
      out = pic->image;
      alpha_ = pic->alpha;
      clear_transparent(out);
      return true;
    }
  return synthesize_view(where.face_id, where.t, out, error, &where.params, where.t2);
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
    const NodePicture* pic = node_image(fr.ref_id, error);
    if (!pic) return false;
    out = pic->image;
    alpha_ = pic->alpha;
    clear_transparent(out);
    return true;
  }
  if (!synthesize_view(fr.ref_id, fr.t, out, error, &fr.projective, fr.t2)) return false;
  if (fr.hole_patch_count == 0) return true;
  bs::HolePatch patch;
  const bs::ChunkRef* chunk = records_->patch(index);
  if (!chunk) return error = "frame " + std::to_string(index) + ": its PTCH has not arrived", false;
  if (!bs::read_patch(*chunk, header(), patch, error) ||
      !core::apply_hole_patch(patch, out, mosaic_, error, threads))
    return false;
  clear_transparent(out);  // a patch sends colour, not alpha
  return true;
}

}  // namespace mm::dec
