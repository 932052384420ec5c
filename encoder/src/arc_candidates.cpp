#include "arc_candidates.h"

#include <algorithm>
#include <cmath>

namespace mm::enc {
namespace {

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

// Where source `src`'s trajectories are sampled: t of each in-between frame
// from A, 1 - t from B, and 1 at the other keyframe.
std::vector<double> trajectory_parameters(const std::vector<double>& t, int src) {
  const std::size_t frames = t.size();
  std::vector<double> s(frames + 1);
  for (std::size_t k = 0; k < frames; ++k) s[k] = src == 0 ? t[k] : 1.0 - t[k];
  s[frames] = 1.0;
  return s;
}

// One source's quadtree, by threshold or (settings.rd_lambda > 0) by rate and
// distortion over the in-between frames.
std::vector<QuadBlock> source_blocks(const SourceView& view, const PixelTracks& tracks, int frames,
                                     const ArcSettings& settings) {
  if (settings.rd_lambda <= 0) return quadtree_blocks(tracks, settings.threshold_px, settings.max_block_log2);
  const std::vector<float> weight = misplacement_weight(*view.color);
  QuadtreeRd rd;
  rd.weight = &weight;
  rd.lambda = settings.rd_lambda;
  rd.shown_targets = frames;
  rd.max_spread = settings.rd_max_spread_px;
  return quadtree_blocks(tracks, settings.threshold_px, settings.max_block_log2, &rd);
}

}  // namespace

ArcTracks track_arc(const SourceView& a, const SourceView& b, const std::vector<Camera>& inbetween) {
  std::vector<Camera> targets_a = inbetween, targets_b = inbetween;
  targets_a.push_back(b.camera);
  targets_b.push_back(a.camera);
  return {track_pixels(a, targets_a), track_pixels(b, targets_b)};
}

bool is_still(const ArcTracks& tracks) {
  return std::max(largest_displacement(tracks[0]), largest_displacement(tracks[1])) < 1.0 / 32;
}

std::vector<ArcCandidate> arc_candidates(const SourceView& a, const SourceView& b, const ArcTracks& tracks,
                                         const std::vector<double>& t, const ArcSettings& settings) {
  const int frames = int(t.size());
  std::vector<ArcCandidate> candidates;
  for (int src = 0; src < 2; ++src) {
    const PixelTracks& source_tracks = tracks[std::size_t(src)];
    const std::vector<double> s = trajectory_parameters(t, src);
    std::vector<QuadBlock> blocks = source_blocks(src == 0 ? a : b, source_tracks, frames, settings);
    for (QuadBlock& qb : blocks) {
      if (frames > 0 && !lands_in_some_frame(qb, frames, source_tracks.width, source_tracks.height)) continue;
      const Trajectory fit =
          fit_trajectory(s, qb.mean, settings.allow_quadratic, settings.quadratic_tolerance_px);
      candidates.push_back({std::move(qb), src, fit});
    }
  }
  return candidates;
}

}  // namespace mm::enc
