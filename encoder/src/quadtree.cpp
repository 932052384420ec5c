#include "quadtree.h"

#include <algorithm>
#include <cmath>

namespace mm::enc {
namespace {

struct Builder {
  const PixelTracks& tracks;
  double threshold;
  std::vector<QuadBlock>& out;

  // Mean and spread of the block's displacements; false if it holds a pixel
  // that cannot be tracked (behind a target camera).
  bool measure(QuadBlock& b) const {
    const int size = 1 << b.size_log2;
    const int x1 = std::min(b.x + size, tracks.width), y1 = std::min(b.y + size, tracks.height);
    const double count = double(x1 - b.x) * double(y1 - b.y);
    b.mean.assign(std::size_t(tracks.targets), glm::dvec2(0));
    glm::dvec3 finite_sum(0);
    int finite = 0;
    glm::dvec3 sky_sum(0);
    double disparity_sum = 0;
    for (int y = b.y; y < y1; ++y)
      for (int x = b.x; x < x1; ++x) {
        const std::size_t i = std::size_t(y) * std::size_t(tracks.width) + std::size_t(x);
        if (!tracks.valid[i]) return false;
        for (int k = 0; k < tracks.targets; ++k) b.mean[std::size_t(k)] += glm::dvec2(tracks.at(k, i));
        const glm::dvec4& w = tracks.world[i];
        disparity_sum += tracks.disparity[i];
        if (w.w != 0) {
          finite_sum += glm::dvec3(w);
          ++finite;
        } else {
          sky_sum += glm::dvec3(w);
        }
      }
    for (glm::dvec2& m : b.mean) m /= count;
    b.disparity = disparity_sum / count;
    b.world = finite ? glm::dvec4(finite_sum / double(finite), 1.0) : glm::dvec4(sky_sum, 0.0);
    b.spread = 0;
    for (int y = b.y; y < y1; ++y)
      for (int x = b.x; x < x1; ++x) {
        const std::size_t i = std::size_t(y) * std::size_t(tracks.width) + std::size_t(x);
        for (int k = 0; k < tracks.targets; ++k)
          b.spread = std::max(b.spread, glm::length(glm::dvec2(tracks.at(k, i)) - b.mean[std::size_t(k)]));
      }
    return true;
  }

  void split(int x, int y, int size_log2) {
    if (x >= tracks.width || y >= tracks.height) return;
    QuadBlock b;
    b.x = x;
    b.y = y;
    b.size_log2 = size_log2;
    const bool trackable = measure(b);
    if (trackable && (b.spread <= threshold || size_log2 == 0)) {
      out.push_back(std::move(b));
      return;
    }
    if (size_log2 == 0) return;  // an untrackable single pixel is dropped
    const int half = 1 << (size_log2 - 1);
    split(x, y, size_log2 - 1);
    split(x + half, y, size_log2 - 1);
    split(x, y + half, size_log2 - 1);
    split(x + half, y + half, size_log2 - 1);
  }
};

}  // namespace

std::vector<QuadBlock> quadtree_blocks(const PixelTracks& tracks, double threshold, int max_size_log2) {
  std::vector<QuadBlock> out;
  Builder builder{tracks, threshold, out};
  const int root = 1 << max_size_log2;
  for (int y = 0; y < tracks.height; y += root)
    for (int x = 0; x < tracks.width; x += root) builder.split(x, y, max_size_log2);
  return out;
}

}  // namespace mm::enc
