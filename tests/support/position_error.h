// Measures how far each source pixel lands, as the decoder moves its block,
// from where exact reprojection puts it. Blocks move as a unit, so this
// includes both the quadtree's and the trajectory's approximations.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "mm/bitstream/fixed_point.h"
#include "mm/bitstream/syntax.h"
#include "mm/encoder/correspondence.h"

namespace mm::testing {

struct PositionErrors {
  std::vector<double> errors;  // px, one per tracked pixel per in-between frame
  std::size_t untracked = 0;   // pixels no block carries
  double max() const { return errors.empty() ? 0 : *std::max_element(errors.begin(), errors.end()); }
  double mean() const {
    double s = 0;
    for (double e : errors) s += e;
    return errors.empty() ? 0 : s / double(errors.size());
  }
  double percentile(double p) const {
    if (errors.empty()) return 0;
    std::vector<double> e = errors;
    const auto k = std::size_t(p * double(e.size() - 1));
    std::nth_element(e.begin(), e.begin() + std::ptrdiff_t(k), e.end());
    return e[k];
  }
};

// `tracks` must have the in-between frames first (as encode_arc builds them);
// `t` are the frames' parameters; source 1 moves by 1 - t.
inline PositionErrors position_errors(const bs::Face& face, int source, const enc::PixelTracks& tracks,
                                      const std::vector<std::uint32_t>& t) {
  const std::size_t n = std::size_t(tracks.width) * std::size_t(tracks.height);
  std::vector<int> owner(n, -1);
  for (std::size_t b = 0; b < face.blocks.size(); ++b) {
    const bs::Block& blk = face.blocks[b];
    if (blk.source != source) continue;
    const int size = 1 << blk.size_log2;
    for (int y = blk.y; y < std::min(blk.y + size, tracks.height); ++y)
      for (int x = blk.x; x < std::min(blk.x + size, tracks.width); ++x)
        owner[std::size_t(y) * std::size_t(tracks.width) + std::size_t(x)] = int(b);
  }
  PositionErrors out;
  for (std::size_t i = 0; i < n; ++i) {
    if (owner[i] < 0) {
      ++out.untracked;
      continue;
    }
    const bs::Block& blk = face.blocks[std::size_t(owner[i])];
    for (std::size_t k = 0; k < t.size(); ++k) {
      const std::uint32_t s = source == 0 ? t[k] : bs::kTOne - t[k];
      const double dx =
          bs::trajectory_displacement(blk.linear_x, blk.quadratic_x, s) / double(bs::kOffsetOne);
      const double dy =
          bs::trajectory_displacement(blk.linear_y, blk.quadratic_y, s) / double(bs::kOffsetOne);
      const glm::vec2 exact = tracks.at(int(k), i);
      out.errors.push_back(std::hypot(dx - exact.x, dy - exact.y));
    }
  }
  return out;
}

}  // namespace mm::testing
