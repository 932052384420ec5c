#include "mm/encoder/arc_encoder.h"

#include <algorithm>
#include <cmath>

#include "arc_candidates.h"
#include "arc_motion.h"
#include "mm/bitstream/fixed_point.h"
#include "mm/encoder/priority.h"

namespace mm::enc {
namespace {

std::int32_t quantise(double px) {
  const double q = std::round(px * bs::kOffsetOne);
  return std::int32_t(std::clamp(q, double(-bs::kMaxCoefficient), double(bs::kMaxCoefficient)));
}

std::vector<std::uint32_t> quantise_t(const std::vector<double>& t) {
  std::vector<std::uint32_t> q;
  q.reserve(t.size());
  for (double v : t) q.push_back(std::uint32_t(std::lround(std::clamp(v, 0.0, 1.0) * bs::kTOne)));
  return q;
}

// The candidate as the stream codes it, in the chosen motion model (its
// disparity label is set later, by the ordering).
bs::Block quantise_block(const ArcCandidate& c, const ArcMotion& motion) {
  bs::Block blk;
  blk.x = std::uint16_t(c.quad.x);
  blk.y = std::uint16_t(c.quad.y);
  blk.size_log2 = std::uint8_t(c.quad.size_log2);
  blk.source = std::uint8_t(c.source);
  if (motion.model == 1) {
    blk.parallax =
        std::uint16_t(std::clamp(std::lround(c.quad.disparity / motion.parallax_unit), 0L, 65535L));
    return blk;
  }
  blk.linear_x = quantise(c.fit.linear.x);
  blk.linear_y = quantise(c.fit.linear.y);
  blk.has_quadratic = c.fit.has_quadratic;
  if (c.fit.has_quadratic) {
    blk.quadratic_x = quantise(c.fit.quadratic.x);
    blk.quadratic_y = quantise(c.fit.quadratic.y);
  }
  return blk;
}

// What the block adds to the arc's statistics: its source, its pixels and
// its fit in the chosen model.
void count_block(const ArcCandidate& c, const ArcMotion& motion, int width, int height, ArcStats& stats) {
  if (motion.model == 1) {
    stats.max_fit_error_px = std::max(stats.max_fit_error_px, c.projective_error);
  } else {
    stats.quadratic_blocks += c.fit.has_quadratic;
    stats.max_fit_error_px = std::max(stats.max_fit_error_px, c.fit.max_error);
  }
  ++stats.blocks[c.source];
  const int size = 1 << c.quad.size_log2;
  stats.pixels +=
      std::size_t(std::min(size, width - c.quad.x)) * std::size_t(std::min(size, height - c.quad.y));
}

// Every candidate quantised, with its depth in the frame the priority is
// ordered in (midway between the keyframes).
std::vector<PrioritisedBlock> quantise_blocks(const std::vector<ArcCandidate>& candidates,
                                              const ArcMotion& motion, const PriorityFrame& common, int width,
                                              int height, ArcStats& stats) {
  std::vector<PrioritisedBlock> blocks;
  blocks.reserve(candidates.size());
  for (const ArcCandidate& c : candidates) {
    PrioritisedBlock pb;
    pb.block = quantise_block(c, motion);
    pb.world = c.quad.world;
    pb.depth = common.depth(c.quad.world);
    count_block(c, motion, width, height, stats);
    blocks.push_back(pb);
  }
  return blocks;
}

void record_motion(const ArcMotion& motion, ArcEncoding& enc) {
  enc.stats.model_error_px[0] = motion.mean_error_px[0];
  enc.stats.model_error_px[1] = motion.mean_error_px[1];
  enc.stats.motion_model = motion.model;
  enc.face.motion_model = std::uint8_t(motion.model);
  if (motion.model != 1) return;
  enc.projective = motion.frames;
  for (std::size_t src = 0; src < 2; ++src)
    for (std::size_t end = 0; end < 2; ++end) enc.face.endpoints[src][end] = motion.endpoints[src][end];
}

// The encoder's check of the order (see priority.h), summed over the
// in-between frames as the decoder will place the blocks.
std::size_t priority_violations(const ArcEncoding& enc, const std::vector<PrioritisedBlock>& blocks,
                                const std::vector<Camera>& inbetween, int width, int height) {
  std::size_t violations = 0;
  for (std::size_t k = 0; k < inbetween.size(); ++k) {
    const auto* exact = enc.face.motion_model == 1 ? &enc.projective[k] : nullptr;
    violations += count_priority_violations(blocks, enc.face.motion_model, inbetween[k],
                                            core::face_params(enc.face, enc.t[k], exact), width, height);
  }
  return violations;
}

void fill_face(const std::vector<PrioritisedBlock>& blocks, int max_block_log2, bs::Face& face) {
  face.source_count = 2;
  face.max_block_log2 = std::uint8_t(max_block_log2);
  face.blocks.reserve(blocks.size());
  for (const PrioritisedBlock& pb : blocks) face.blocks.push_back(pb.block);
}

}  // namespace

ArcEncoding encode_arc(const SourceView& a, const SourceView& b, const std::vector<Camera>& inbetween,
                       const ArcSettings& settings) {
  ArcEncoding enc;
  const ArcTracks tracks = track_arc(a, b, inbetween);
  const std::vector<double> t = fit_frame_parameters(tracks[0], tracks[1]);
  enc.t = quantise_t(t);
  if (is_still(tracks)) {
    enc.stats.still = true;
    return enc;
  }
  const int width = tracks[0].width, height = tracks[0].height;
  std::vector<ArcCandidate> candidates = arc_candidates(a, b, tracks, t, settings);
  const ArcMotion motion =
      choose_arc_motion(a.camera, b.camera, inbetween, candidates, width, height, settings.motion_model);
  record_motion(motion, enc);
  std::vector<PrioritisedBlock> blocks =
      quantise_blocks(candidates, motion, common_frame(a.camera, b.camera), width, height, enc.stats);
  sort_into_stream_order(blocks, settings.max_block_log2);
  if (settings.check_priority)
    enc.stats.priority_violations = priority_violations(enc, blocks, inbetween, width, height);
  fill_face(blocks, settings.max_block_log2, enc.face);
  return enc;
}

}  // namespace mm::enc
