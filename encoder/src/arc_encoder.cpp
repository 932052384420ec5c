#include "mm/enc/arc_encoder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mm/bitstream/block_list.h"
#include "mm/bitstream/fixed_point.h"
#include "mm/enc/correspondence.h"
#include "priority.h"
#include "quadtree.h"
#include "trajectory_fit.h"

namespace mm::enc {
namespace {

std::int32_t quantise(double px) {
  const double q = std::round(px * bs::kOffsetOne);
  return std::int32_t(std::clamp(q, double(-bs::kMaxCoefficient), double(bs::kMaxCoefficient)));
}

std::uint32_t quantise_t(double t) {
  return std::uint32_t(std::lround(std::clamp(t, 0.0, 1.0) * bs::kTOne));
}

double largest_displacement(const PixelTracks& t) {
  double m = 0;
  for (const glm::vec2& d : t.displacement) m = std::max(m, double(std::max(std::abs(d.x), std::abs(d.y))));
  return m;
}

// True if the block, moved by its mean displacement, reaches the frame in at
// least one in-between frame: blocks that never do need not be sent.
bool lands_in_some_frame(const QuadBlock& b, int frames, int width, int height) {
  const double size = double(1 << b.size_log2);
  for (int k = 0; k < frames; ++k) {
    const glm::dvec2 d = b.mean[std::size_t(k)];
    if (b.x + d.x + size > -1 && b.x + d.x < width + 1 && b.y + d.y + size > -1 && b.y + d.y < height + 1)
      return true;
  }
  return false;
}

}  // namespace

ArcEncoding encode_arc(const SourceView& a, const SourceView& b, const std::vector<Camera>& inbetween,
                       const ArcSettings& settings) {
  ArcEncoding enc;
  const int frames = int(inbetween.size());
  std::vector<Camera> targets_a = inbetween, targets_b = inbetween;
  targets_a.push_back(b.camera);
  targets_b.push_back(a.camera);
  const PixelTracks ta = track_pixels(a, targets_a);
  const PixelTracks tb = track_pixels(b, targets_b);

  const std::vector<double> t = fit_frame_parameters(ta, tb);
  for (double v : t) enc.t.push_back(quantise_t(v));

  // Still camera: nothing moves by even 1/32 px, so send no blocks.
  if (std::max(largest_displacement(ta), largest_displacement(tb)) < 1.0 / 32) {
    enc.stats.still = true;
    return enc;
  }

  const PriorityFrame common = common_frame(a.camera, b.camera);
  std::vector<PrioritisedBlock> all;
  for (int src = 0; src < 2; ++src) {
    const PixelTracks& tracks = src == 0 ? ta : tb;
    std::vector<QuadBlock> blocks = quadtree_blocks(tracks, settings.threshold_px, settings.max_block_log2);
    std::vector<double> s(std::size_t(frames) + 1);
    for (int k = 0; k < frames; ++k)
      s[std::size_t(k)] = src == 0 ? t[std::size_t(k)] : 1.0 - t[std::size_t(k)];
    s[std::size_t(frames)] = 1.0;
    for (QuadBlock& qb : blocks) {
      if (frames > 0 && !lands_in_some_frame(qb, frames, tracks.width, tracks.height)) continue;
      const Trajectory fit =
          fit_trajectory(s, qb.mean, settings.allow_quadratic, settings.quadratic_tolerance_px);
      PrioritisedBlock pb;
      bs::Block& blk = pb.block;
      blk.x = std::uint16_t(qb.x);
      blk.y = std::uint16_t(qb.y);
      blk.size_log2 = std::uint8_t(qb.size_log2);
      blk.source = std::uint8_t(src);
      blk.linear_x = quantise(fit.linear.x);
      blk.linear_y = quantise(fit.linear.y);
      blk.has_quadratic = fit.has_quadratic;
      if (fit.has_quadratic) {
        blk.quadratic_x = quantise(fit.quadratic.x);
        blk.quadratic_y = quantise(fit.quadratic.y);
        ++enc.stats.quadratic_blocks;
      }
      pb.world = qb.world;
      pb.depth = common.depth(qb.world);
      enc.stats.max_fit_error_px = std::max(enc.stats.max_fit_error_px, fit.max_error);
      ++enc.stats.blocks[src];
      const int size = 1 << qb.size_log2;
      enc.stats.pixels += std::size_t(std::min(size, tracks.width - qb.x)) *
                          std::size_t(std::min(size, tracks.height - qb.y));
      all.push_back(pb);
    }
  }
  order_back_to_front(all);
  // The stream does not carry the order: decoders derive it from the labels.
  const int root_log2 = settings.max_block_log2;
  std::stable_sort(all.begin(), all.end(), [root_log2](const PrioritisedBlock& p, const PrioritisedBlock& q) {
    return bs::drawn_before(p.block, q.block, root_log2);
  });
  if (settings.check_priority) {
    for (int k = 0; k < frames; ++k)
      enc.stats.priority_violations += count_priority_violations(
          all, inbetween[std::size_t(k)], dec::arc_params(enc.t[std::size_t(k)]), ta.width, ta.height);
  }
  enc.face.source_count = 2;
  enc.face.max_block_log2 = std::uint8_t(settings.max_block_log2);
  enc.face.blocks.reserve(all.size());
  for (const PrioritisedBlock& pb : all) enc.face.blocks.push_back(pb.block);
  return enc;
}

}  // namespace mm::enc
