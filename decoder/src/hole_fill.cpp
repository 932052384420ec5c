#include "hole_fill.h"

#include "canvas.h"

namespace mm::dec {
namespace {

struct Filled {
  std::size_t index;
  std::uint8_t rgb[3];
  std::uint16_t label;
};

constexpr int kNeighbourDx[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
constexpr int kNeighbourDy[8] = {-1, -1, -1, 0, 0, 1, 1, 1};

}  // namespace

FillStats fill_holes(RgbImage& image, std::vector<std::uint8_t>& coverage,
                     std::vector<std::uint16_t>& labels) {
  FillStats stats;
  const int w = image.width, h = image.height;
  std::vector<std::size_t> frontier;
  for (std::size_t i = 0; i < coverage.size(); ++i)
    if (!coverage[i]) ++stats.holes;
  if (stats.holes == 0 || stats.holes == coverage.size())
    return stats;  // nothing to do, or nothing to fill from

  auto touches_covered = [&](int x, int y) {
    for (int k = 0; k < 8; ++k) {
      const int nx = x + kNeighbourDx[k], ny = y + kNeighbourDy[k];
      if (nx >= 0 && ny >= 0 && nx < w && ny < h &&
          coverage[std::size_t(ny) * std::size_t(w) + std::size_t(nx)])
        return true;
    }
    return false;
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
      if (!coverage[i] && touches_covered(x, y)) frontier.push_back(i);
    }

  std::vector<Filled> filled;
  std::vector<std::uint8_t> queued(coverage.size(), 0);
  while (!frontier.empty()) {
    ++stats.rounds;
    filled.clear();
    for (const std::size_t i : frontier) {
      const int x = int(i % std::size_t(w)), y = int(i / std::size_t(w));
      // The farthest covered neighbour decides which surface fills the pixel.
      std::uint16_t farthest = 0xFFFF;
      for (int k = 0; k < 8; ++k) {
        const int nx = x + kNeighbourDx[k], ny = y + kNeighbourDy[k];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const std::size_t n = std::size_t(ny) * std::size_t(w) + std::size_t(nx);
        if (coverage[n] && labels[n] < farthest) farthest = labels[n];
      }
      std::uint32_t sum[3] = {0, 0, 0}, count = 0;
      for (int k = 0; k < 8; ++k) {
        const int nx = x + kNeighbourDx[k], ny = y + kNeighbourDy[k];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const std::size_t n = std::size_t(ny) * std::size_t(w) + std::size_t(nx);
        if (!coverage[n] || !same_surface(labels[n], farthest)) continue;
        for (int c = 0; c < 3; ++c) sum[c] += image.pixels[n * 3 + std::size_t(c)];
        ++count;
      }
      Filled f{i, {}, farthest};
      for (int c = 0; c < 3; ++c) f.rgb[c] = std::uint8_t((sum[c] + count / 2) / count);
      filled.push_back(f);
    }
    // Commit the round, then gather the next frontier from the new pixels.
    for (const Filled& f : filled) {
      coverage[f.index] = 1;
      labels[f.index] = f.label;
      for (int c = 0; c < 3; ++c) image.pixels[f.index * 3 + std::size_t(c)] = f.rgb[c];
    }
    frontier.clear();
    for (const Filled& f : filled) {
      const int x = int(f.index % std::size_t(w)), y = int(f.index / std::size_t(w));
      for (int k = 0; k < 8; ++k) {
        const int nx = x + kNeighbourDx[k], ny = y + kNeighbourDy[k];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const std::size_t n = std::size_t(ny) * std::size_t(w) + std::size_t(nx);
        if (!coverage[n] && !queued[n]) {
          queued[n] = 1;
          frontier.push_back(n);
        }
      }
    }
  }
  return stats;
}

}  // namespace mm::dec
