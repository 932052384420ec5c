#include "quadtree.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mm::enc {
namespace {

struct Builder {
  const PixelTracks& tracks;
  double threshold;
  std::vector<QuadBlock>& out;
  const QuadtreeRd* rd = nullptr;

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
    b.distortion = 0;
    for (int y = b.y; y < y1; ++y)
      for (int x = b.x; x < x1; ++x) {
        const std::size_t i = std::size_t(y) * std::size_t(tracks.width) + std::size_t(x);
        double squared = 0;
        for (int k = 0; k < tracks.targets; ++k) {
          const glm::dvec2 e = glm::dvec2(tracks.at(k, i)) - b.mean[std::size_t(k)];
          b.spread = std::max(b.spread, glm::length(e));
          if (rd && k < rd->shown_targets) squared += glm::dot(e, e);
        }
        if (rd) b.distortion += double((*rd->weight)[i]) * squared;
      }
    return true;
  }

  // The cheapest way to cover the block at (x, y): whole, or as the best
  // covers of its quarters; appends its blocks and returns its cost.
  double best(int x, int y, int size_log2) {
    if (x >= tracks.width || y >= tracks.height) return 0;
    QuadBlock b;
    b.x = x;
    b.y = y;
    b.size_log2 = size_log2;
    const bool trackable = measure(b);
    const double block_cost = rd->lambda * rd->block_bits;
    const double whole = trackable && b.spread <= rd->max_spread ? b.distortion + block_cost
                                                                 : std::numeric_limits<double>::infinity();
    if (size_log2 == 0) {
      if (!trackable) return 0;  // an untrackable single pixel is dropped
      out.push_back(std::move(b));
      return whole;
    }
    // The quarters inside the frame cost at least their blocks' bits, so a
    // whole block cheaper than that wins without looking further.
    const int half = 1 << (size_log2 - 1);
    const int quarters = (x + half < tracks.width ? 2 : 1) * (y + half < tracks.height ? 2 : 1);
    if (whole <= block_cost * quarters) {
      out.push_back(std::move(b));
      return whole;
    }
    const std::size_t mark = out.size();
    const double split = best(x, y, size_log2 - 1) + best(x + half, y, size_log2 - 1) +
                         best(x, y + half, size_log2 - 1) + best(x + half, y + half, size_log2 - 1);
    if (whole <= split) {
      out.resize(mark);
      out.push_back(std::move(b));
      return whole;
    }
    return split;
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

std::vector<QuadBlock> quadtree_blocks(const PixelTracks& tracks, double threshold, int max_size_log2,
                                       const QuadtreeRd* rd) {
  std::vector<QuadBlock> out;
  Builder builder{tracks, threshold, out, rd};
  const int root = 1 << max_size_log2;
  for (int y = 0; y < tracks.height; y += root)
    for (int x = 0; x < tracks.width; x += root) {
      if (rd)
        builder.best(x, y, max_size_log2);
      else
        builder.split(x, y, max_size_log2);
    }
  return out;
}

std::vector<float> misplacement_weight(const RgbImage& image) {
  const int w = image.width, h = image.height;
  std::vector<float> weight(std::size_t(w) * std::size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Central differences, one-sided at the border.
      const int xl = std::max(x - 1, 0), xr = std::min(x + 1, w - 1);
      const int yu = std::max(y - 1, 0), yd = std::min(y + 1, h - 1);
      const double dx = xr > xl ? 1.0 / (xr - xl) : 0, dy = yd > yu ? 1.0 / (yd - yu) : 0;
      double g = 0;
      for (int c = 0; c < 3; ++c) {
        const double gx = (double(image.at(xr, y)[c]) - double(image.at(xl, y)[c])) * dx;
        const double gy = (double(image.at(x, yd)[c]) - double(image.at(x, yu)[c])) * dy;
        g += gx * gx + gy * gy;
      }
      // A misplacement in a random direction changes a sample by the
      // gradient's component along it: half the squared gradient on average.
      weight[std::size_t(y) * std::size_t(w) + std::size_t(x)] = float(0.5 * g);
    }
  return weight;
}

}  // namespace mm::enc
