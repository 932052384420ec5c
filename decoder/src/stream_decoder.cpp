#include "stream_decoder.h"

#include <algorithm>

#include "mm/bitstream/alpha_mask.h"
#include "mm/bitstream/fixed_point.h"
#include "mm/bitstream/predicted_keyframe.h"
#include "mm/core/hole_patch_decoder.h"
#include "mm/core/keyframe_decoder.h"
#include "mm/core/predicted_keyframe.h"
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

const bs::NodeGeometry* StreamDecoder::geometry(std::uint32_t node, const std::string& who,
                                                std::string& error) {
  for (auto& [nid, g] : geometries_)
    if (nid == node) return &g;
  const bs::ChunkRef* chunk = records_->geometry(node);
  if (!chunk) return error = who + ": node " + std::to_string(node) + " has no geometry (GEOM)", nullptr;
  bs::NodeGeometry g;
  if (!bs::read_geometry(*chunk, header(), g, error)) return nullptr;
  if (geometries_.size() >= kGeometryCache) geometries_.pop_front();
  geometries_.emplace_back(node, std::move(g));
  return &geometries_.back().second;
}

StreamDecoder::NodeRef StreamDecoder::cached_node(std::uint32_t id) const {
  for (const auto& [nid, pic] : nodes_)
    if (nid == id) return pic;
  return nullptr;
}

bool StreamDecoder::parse_link(std::uint32_t id, ChainLink& link, std::string& error) const {
  const bs::ChunkRef* chunk = records_->node(id);
  if (!chunk) return error = "node " + std::to_string(id) + " is not in the stream", false;
  link.id = id;
  link.chunk = chunk;
  if (!bs::read_node(*chunk, link.node, error, header().alpha)) return false;
  if (link.node.keyframe_codec != bs::kKeyframePredicted) return true;
  // spec.md 5.6.3, in its order: the payload alone, then the stream.
  const std::string where = bs::describe(*chunk, id) + ": ";
  std::string why;
  if (!bs::read_predicted_keyframe(link.node.payload.data(), link.node.payload.size(), link.predicted, why))
    return error = where + why, false;
  const std::uint32_t ref = link.predicted.ref_node_id;
  const std::string ref_name = "predicted keyframe: reference node " + std::to_string(ref);
  if (records_->version_major() != bs::kVersionMajorGeometry)
    return error = where + "predicted keyframe: needs a version 2 stream", false;
  if (ref >= header().node_count) return error = where + ref_name + " does not exist", false;
  if (ref == id) return error = where + "predicted keyframe: a node cannot reference itself", false;
  const bs::ChunkRef* ref_chunk = records_->node(ref);
  if (!ref_chunk || ref_chunk->offset >= chunk->offset)
    return error = where + ref_name + " does not precede it", false;
  const bs::ChunkRef* ref_geometry = records_->geometry(ref);
  if (!ref_geometry || ref_geometry->offset >= chunk->offset)
    return error = where + ref_name + " has no earlier geometry (GEOM)", false;
  return true;
}

StreamDecoder::NodeRef StreamDecoder::node_image(std::uint32_t id, std::string& error) {
  if (NodeRef pic = cached_node(id)) return pic;
  // A predicted keyframe needs its reference, which may be predicted too:
  // follow the references down to an intra or a cached keyframe (checking
  // each node as spec.md 5.6.3 does before it recurses), then decode up.
  std::vector<ChainLink> chain(1);
  if (!parse_link(id, chain[0], error)) return nullptr;
  NodeRef base;
  while (chain.back().node.keyframe_codec == bs::kKeyframePredicted) {
    const std::uint32_t ref = chain.back().predicted.ref_node_id;
    if ((base = cached_node(ref))) break;
    if (chain.size() > std::size_t(bs::kMaxPredictionDepth))
      return error = bs::describe(*chain.back().chunk, chain.back().id) +
                     ": predicted keyframe: more than 64 predicted keyframes in a chain",
             nullptr;
    chain.emplace_back();
    if (!parse_link(ref, chain.back(), error)) return nullptr;
  }
  // The chain's predicted keyframes, the cached base's included, are at
  // most kMaxPredictionDepth: caching never changes a result.
  const std::size_t predicted_above_base =
      std::size_t(std::count_if(chain.begin(), chain.end(), [](const ChainLink& l) {
        return l.node.keyframe_codec == bs::kKeyframePredicted;
      }));
  if (base && predicted_above_base + std::size_t(base->depth) > std::size_t(bs::kMaxPredictionDepth))
    return error = bs::describe(*chain.back().chunk, chain.back().id) +
                   ": predicted keyframe: more than 64 predicted keyframes in a chain",
           nullptr;
  // Decoded bottom-up; the reference of each is the one below it, or base.
  std::vector<std::shared_ptr<NodePicture>> decoded(chain.size());
  for (std::size_t k = chain.size(); k-- > 0;) {
    const ChainLink& link = chain[k];
    decoded[k] = std::make_shared<NodePicture>();
    NodePicture& pic = *decoded[k];
    const std::string where = bs::describe(*link.chunk, link.id) + ": ";
    std::string why;
    if (link.node.keyframe_codec == bs::kKeyframePredicted) {
      const NodePicture& ref = k + 1 < chain.size() ? *decoded[k + 1] : *base;
      const bs::NodeGeometry* g =
          geometry(link.predicted.ref_node_id, bs::describe(*link.chunk, link.id), error);
      if (!g) return nullptr;
      core::predict_keyframe(ref.image, *g, link.predicted.ref_params, scratch_, prediction_, threads);
      if (!core::add_keyframe_residual(prediction_, link.predicted.residual_codec, link.predicted.residual,
                                       link.predicted.residual_size, pic.image, residual_, why, threads))
        return error = where + why, nullptr;
      pic.depth = ref.depth + 1;
    } else if (!core::decode_keyframe(link.node.keyframe_codec, link.node.payload.data(),
                                      link.node.payload.size(), int(header().width), int(header().height),
                                      pic.image, why, threads)) {
      return error = where + why, nullptr;
    }
    if (header().alpha && !bs::decode_alpha_mask(link.node.alpha.data(), link.node.alpha.size(),
                                                 int(header().width), int(header().height), pic.alpha, why))
      return error = where + why, nullptr;
  }
  // Kept bottom-up, so the requested node and its nearest references stay.
  // Callers hold their own references: eviction never frees what they use.
  for (std::size_t k = chain.size(); k-- > 0;) {
    if (nodes_.size() >= kNodeCache) nodes_.pop_front();
    nodes_.emplace_back(chain[k].id, decoded[k]);
  }
  return decoded[0];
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
    const bs::NodeGeometry* g =
        geometry(f.node_ids[std::size_t(s)], bs::describe(face_chunk, f.face_id), error);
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
  NodeRef held[3];
  for (int s = 0; s < f->source_count; ++s) {
    held[s] = node_image(f->node_ids[std::size_t(s)], error);
    if (!held[s]) return false;
    sources[s] = &held[s]->image;
  }
  const NodeRef& first = held[0];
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
      const NodeRef pic = node_image(f.node_ids[std::size_t(s)], error);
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
    const NodeRef pic = node_image(fr.ref_id, error);
    if (!pic) return false;
    out = pic->image;
    alpha_ = pic->alpha;
    clear_transparent(out);
    return true;
  }
  if (!synthesize_view(fr.ref_id, fr.t, out, error, &fr.projective, fr.t2)) return false;
  if (fr.hole_patch_count & bs::kFramePatched) {
    bs::HolePatch patch;
    const bs::ChunkRef* chunk = records_->patch(index);
    if (!chunk) return error = "frame " + std::to_string(index) + ": its PTCH has not arrived", false;
    if (!bs::read_patch(*chunk, header(), patch, error) ||
        !core::apply_hole_patch(patch, out, mosaic_, error, threads))
      return false;
  }
  if (fr.hole_patch_count & bs::kFrameResidual) {
    bs::FrameResidual residual;
    const bs::ChunkRef* chunk = records_->residual(index);
    if (!chunk) return error = "frame " + std::to_string(index) + ": its RESD has not arrived", false;
    std::string why;
    if (!bs::read_frame_residual(*chunk, header(), residual, error)) return false;
    if (!core::add_frame_residual(residual, out, residual_, why, threads))
      return error = bs::describe(*chunk, index) + ": " + why, false;
  }
  if (fr.hole_patch_count != 0) clear_transparent(out);  // corrections send colour, not alpha
  return true;
}

}  // namespace mm::dec
