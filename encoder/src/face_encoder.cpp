#include "mm/encoder/face_encoder.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mm/encoder/correspondence.h"
#include "mm/encoder/priority.h"
#include "projective_model.h"
#include "quadtree.h"

namespace mm::enc {
namespace {

// Each source tracked into every target and every other node, so blocks hold
// together wherever the face is viewed from, and cut into quadtree blocks.
std::vector<std::vector<QuadBlock>> face_blocks(std::span<const SourceView> sources,
                                                const std::vector<FaceTarget>& targets,
                                                const ArcSettings& settings) {
  std::vector<Camera> cameras;
  for (const FaceTarget& t : targets) cameras.push_back(t.camera);
  for (const SourceView& s : sources) cameras.push_back(s.camera);
  std::vector<std::vector<QuadBlock>> blocks(sources.size());
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const PixelTracks tracks = track_pixels(sources[s], cameras);
    blocks[s] = quadtree_blocks(tracks, settings.threshold_px, settings.max_block_log2);
  }
  return blocks;
}

double face_parallax_unit(const std::vector<std::vector<QuadBlock>>& blocks) {
  std::vector<double> disparities;
  for (const std::vector<QuadBlock>& source_blocks : blocks)
    for (const QuadBlock& b : source_blocks) disparities.push_back(b.disparity);
  return parallax_unit(std::move(disparities));
}

// Every target seen from each source, and each source from each node, in
// fixed point; throws where a camera is too far for the syntax's bounds.
void quantise_face_projective(std::span<const SourceView> sources, const std::vector<FaceTarget>& targets,
                              double unit, FaceEncoding& enc) {
  const std::size_t n = sources.size();
  enc.projective.assign(targets.size(), std::vector<bs::ProjectiveParams>(n));
  for (std::size_t k = 0; k < targets.size(); ++k)
    for (std::size_t s = 0; s < n; ++s)
      if (!quantise_projective(projective_between(sources[s].camera, targets[k].camera), unit,
                               enc.projective[k][s]))
        throw std::runtime_error("a target camera is too far from the face's nodes for the projective model");
  for (std::size_t s = 0; s < n; ++s)
    for (std::size_t j = 0; j < n; ++j)
      if (!quantise_projective(projective_between(sources[s].camera, sources[j].camera), unit,
                               enc.face.endpoints[s][j]))
        throw std::runtime_error("the face's nodes are too far apart for the projective model");
}

// Priority in a frame at the nodes' mean position and mean view axis.
PriorityFrame face_priority_frame(std::span<const SourceView> sources) {
  PriorityFrame common;
  glm::dvec3 centre(0), forward(0);
  for (const SourceView& s : sources) {
    centre += glm::dvec3(s.camera.cam_to_world[3]);
    forward -= glm::dvec3(s.camera.cam_to_world[2]);
  }
  common.centre = centre / double(sources.size());
  common.forward =
      glm::length(forward) > 1e-9 ? glm::normalize(forward) : -glm::dvec3(sources[0].camera.cam_to_world[2]);
  return common;
}

// Every source's blocks quantised (projective: a parallax per block), with
// their depth in the common frame; counts them into `stats`.
std::vector<PrioritisedBlock> quantise_face_blocks(const std::vector<std::vector<QuadBlock>>& blocks,
                                                   double unit, const PriorityFrame& common, int width,
                                                   int height, ArcStats& stats) {
  std::vector<PrioritisedBlock> all;
  for (std::size_t s = 0; s < blocks.size(); ++s) {
    for (const QuadBlock& qb : blocks[s]) {
      PrioritisedBlock pb;
      pb.block.x = std::uint16_t(qb.x);
      pb.block.y = std::uint16_t(qb.y);
      pb.block.size_log2 = std::uint8_t(qb.size_log2);
      pb.block.source = std::uint8_t(s);
      pb.block.parallax = std::uint16_t(std::clamp(std::lround(qb.disparity / unit), 0L, 65535L));
      pb.world = qb.world;
      pb.depth = common.depth(qb.world);
      all.push_back(pb);
      ++stats.blocks[std::min<std::size_t>(s, 1)];
      const int size = 1 << qb.size_log2;
      stats.pixels += std::size_t(std::min(size, width - qb.x)) * std::size_t(std::min(size, height - qb.y));
    }
  }
  return all;
}

}  // namespace

FaceEncoding encode_projective_face(std::span<const SourceView> sources,
                                    const std::vector<FaceTarget>& targets, const ArcSettings& settings) {
  const std::size_t n = sources.size();
  if (n < 2 || n > 3) throw std::invalid_argument("a face has 2 or 3 sources");
  FaceEncoding enc;
  enc.face.source_count = std::uint8_t(n);
  enc.face.motion_model = 1;
  enc.face.max_block_log2 = std::uint8_t(settings.max_block_log2);
  const std::vector<std::vector<QuadBlock>> blocks = face_blocks(sources, targets, settings);
  const double unit = face_parallax_unit(blocks);
  quantise_face_projective(sources, targets, unit, enc);
  const int width = sources[0].color->width, height = sources[0].color->height;
  std::vector<PrioritisedBlock> all =
      quantise_face_blocks(blocks, unit, face_priority_frame(sources), width, height, enc.stats);
  sort_into_stream_order(all, settings.max_block_log2);
  for (const PrioritisedBlock& pb : all) enc.face.blocks.push_back(pb.block);
  enc.stats.motion_model = 1;
  return enc;
}

}  // namespace mm::enc
