#include "hole_fill.h"

#include <algorithm>

#include "canvas.h"

namespace mm::dec {
namespace {

constexpr std::int32_t kNone = -1;
// Gaps up to 2 px between two pixels of one surface are cracks, not holes.
constexpr std::uint32_t kCrackSpan = 3;

// For every pixel of a line (stride apart), the index of the nearest covered
// pixel before it and after it along the line, or kNone.
void nearest_along(const std::uint8_t* coverage, std::size_t start, std::size_t stride, int length,
                   std::int32_t* before, std::int32_t* after) {
  std::int32_t last = kNone;
  for (int k = 0; k < length; ++k) {
    const std::size_t i = start + std::size_t(k) * stride;
    before[k] = last;
    if (coverage[i]) last = std::int32_t(i);
  }
  last = kNone;
  for (int k = length - 1; k >= 0; --k) {
    const std::size_t i = start + std::size_t(k) * stride;
    after[k] = last;
    if (coverage[i]) last = std::int32_t(i);
  }
}

struct Candidate {
  std::int32_t index = kNone;
  std::uint32_t distance = 0;
};

}  // namespace

FillStats fill_holes(RgbImage& image, std::vector<std::uint8_t>& coverage,
                     std::vector<std::uint16_t>& labels) {
  FillScratch scratch;
  return fill_holes(image, coverage, labels, scratch);
}

FillStats fill_holes(RgbImage& image, std::vector<std::uint8_t>& coverage, std::vector<std::uint16_t>& labels,
                     FillScratch& scratch) {
  FillStats stats;
  const int w = image.width, h = image.height;
  const std::size_t n = coverage.size();
  for (std::size_t i = 0; i < n; ++i) stats.holes += coverage[i] == 0;
  if (stats.holes == 0 || stats.holes == n) return stats;  // nothing to do, or nothing to fill from

  // left/right per pixel from the rows, up/down from the columns.
  // resize() keeps capacity; every entry is written before it is read.
  for (auto* v : {&scratch.left, &scratch.right, &scratch.up, &scratch.down}) v->resize(n);
  scratch.filled_now.resize(n);
  scratch.rgb_now.resize(n * 3);
  std::vector<std::int32_t>& left = scratch.left;
  std::vector<std::int32_t>& right = scratch.right;
  std::vector<std::int32_t>& up = scratch.up;
  std::vector<std::int32_t>& down = scratch.down;
  std::vector<std::uint8_t>& filled_now = scratch.filled_now;
  std::vector<std::uint8_t>& rgb_now = scratch.rgb_now;
  std::size_t remaining = stats.holes;
  while (remaining > 0) {
    ++stats.rounds;
    for (int y = 0; y < h; ++y) {
      const std::size_t row = std::size_t(y) * std::size_t(w);
      nearest_along(coverage.data(), row, 1, w, &left[row], &right[row]);
    }
    // Columns swept a row at a time, so memory is read in order: the nearest
    // covered pixel above a pixel is the one above it, or the one above that.
    for (std::size_t x = 0; x < std::size_t(w); ++x) up[x] = kNone;
    for (std::size_t i = std::size_t(w); i < n; ++i)
      up[i] = coverage[i - std::size_t(w)] ? std::int32_t(i - std::size_t(w)) : up[i - std::size_t(w)];
    for (std::size_t x = n - std::size_t(w); x < n; ++x) down[x] = kNone;
    for (std::size_t i = n - std::size_t(w); i-- > 0;)
      down[i] = coverage[i + std::size_t(w)] ? std::int32_t(i + std::size_t(w)) : down[i + std::size_t(w)];
    // Every hole of this pass is computed from the coverage before it, then
    // committed together, so the result does not depend on scan order.
    std::size_t progress = 0;
    std::fill(filled_now.begin(), filled_now.end(), 0);
    for (std::size_t i = 0; i < n; ++i) {
      if (coverage[i]) continue;
      const int x = int(i % std::size_t(w)), y = int(i / std::size_t(w));
      Candidate c[4];
      if (left[i] != kNone) c[0] = {left[i], std::uint32_t(x - int(std::size_t(left[i]) % std::size_t(w)))};
      if (right[i] != kNone)
        c[1] = {right[i], std::uint32_t(int(std::size_t(right[i]) % std::size_t(w)) - x)};
      if (up[i] != kNone) c[2] = {up[i], std::uint32_t(y - int(std::size_t(up[i]) / std::size_t(w)))};
      if (down[i] != kNone) c[3] = {down[i], std::uint32_t(int(std::size_t(down[i]) / std::size_t(w)) - y)};
      // A crack: covered pixels of one surface close on both sides, along
      // the row or the column. It closes with that surface, even when the
      // other direction would reach a farther one.
      bool use[4] = {false, false, false, false};
      std::uint16_t farthest = 0xFFFF;
      for (int pair = 0; pair < 2; ++pair) {
        const Candidate &p = c[2 * pair], &q = c[2 * pair + 1];
        if (p.index == kNone || q.index == kNone || p.distance + q.distance > kCrackSpan) continue;
        const std::uint16_t lp = labels[std::size_t(p.index)], lq = labels[std::size_t(q.index)];
        if (!same_surface(lp, lq)) continue;
        const std::uint16_t far = lp < lq ? lp : lq;
        if (far < farthest) farthest = far;
        use[2 * pair] = use[2 * pair + 1] = true;
      }
      bool crack = use[0] || use[2];
      if (crack && use[0] && use[2]) {
        // Two cracks crossing: keep the pair(s) on the farther surface.
        for (int k = 0; k < 4; ++k) use[k] = same_surface(labels[std::size_t(c[k].index)], farthest);
      }
      if (!crack) {
        // A disocclusion: only the farthest surface in sight may fill it.
        for (const Candidate& k : c)
          if (k.index != kNone && labels[std::size_t(k.index)] < farthest)
            farthest = labels[std::size_t(k.index)];
        for (int k = 0; k < 4; ++k)
          use[k] = c[k].index != kNone && same_surface(labels[std::size_t(c[k].index)], farthest);
      }
      if (!(use[0] || use[1] || use[2] || use[3])) continue;
      std::uint32_t sum[3] = {0, 0, 0}, total = 0;
      for (int k = 0; k < 4; ++k) {
        if (!use[k]) continue;
        // Inverse distance: the nearer side of a surface counts more.
        const std::uint32_t weight = 65536u / c[k].distance;
        for (int ch = 0; ch < 3; ++ch)
          sum[ch] += weight * image.pixels[std::size_t(c[k].index) * 3 + std::size_t(ch)];
        total += weight;
      }
      for (int ch = 0; ch < 3; ++ch)
        rgb_now[i * 3 + std::size_t(ch)] = std::uint8_t((sum[ch] + total / 2) / total);
      filled_now[i] = 1;
      labels[i] = farthest;
      ++progress;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!filled_now[i]) continue;
      coverage[i] = 1;
      for (int ch = 0; ch < 3; ++ch) image.pixels[i * 3 + std::size_t(ch)] = rgb_now[i * 3 + std::size_t(ch)];
    }
    remaining -= progress;
    if (progress == 0) break;  // cannot happen while something is covered; kept as a guard
  }
  return stats;
}

}  // namespace mm::dec
