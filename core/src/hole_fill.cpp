#include "mm/core/hole_fill.h"

#include <cstring>

#include "mm/core/canvas.h"

namespace mm::core {
namespace {

constexpr std::int32_t kNone = -1;
// Gaps up to 2 px between two pixels of one surface are cracks, not holes.
constexpr std::uint32_t kCrackSpan = 3;

// Appends every uncovered pixel, in raster order. Holes are rare, so runs of
// eight covered pixels are skipped a word at a time.
void collect_holes(const std::vector<std::uint8_t>& coverage, std::vector<FillHole>& holes) {
  holes.clear();
  const std::uint8_t* c = coverage.data();
  const std::size_t n = coverage.size();
  std::size_t i = 0;
  while (i < n) {
    if (i + 8 <= n) {
      std::uint64_t v;
      std::memcpy(&v, c + i, 8);
      const bool has_zero = ((v - 0x0101010101010101ull) & ~v & 0x8080808080808080ull) != 0;
      if (!has_zero) {
        i += 8;
        continue;
      }
    }
    if (!c[i]) holes.push_back(FillHole{std::uint32_t(i), {kNone, kNone, kNone, kNone}, {0, 0, 0}, 0, 0});
    ++i;
  }
}

// The nearest covered pixel in each direction, from the holes alone: in
// raster order the pixel before a hole (or above it) is either covered, and
// is the candidate, or a hole seen earlier, whose candidate is shared. The
// same backwards gives right and down. Each column remembers the last hole's
// candidate, which is read only when the pixel next to it was that hole.
void find_candidates(const std::vector<std::uint8_t>& coverage, int width, int height,
                     std::vector<FillHole>& holes, FillScratch& scratch) {
  const std::uint32_t w = std::uint32_t(width), n = std::uint32_t(width) * std::uint32_t(height);
  scratch.up_in_column.resize(w);
  scratch.down_in_column.resize(w);
  std::int32_t* up = scratch.up_in_column.data();
  std::int32_t* down = scratch.down_in_column.data();
  std::int32_t left = kNone;
  for (FillHole& hole : holes) {
    const std::uint32_t i = hole.index, x = i % w;
    if (x > 0)
      left = coverage[i - 1] ? std::int32_t(i - 1) : left;
    else
      left = kNone;
    hole.candidate[0] = left;
    if (i >= w)
      up[x] = coverage[i - w] ? std::int32_t(i - w) : up[x];
    else
      up[x] = kNone;
    hole.candidate[2] = up[x];
  }
  std::int32_t right = kNone;
  for (std::size_t k = holes.size(); k-- > 0;) {
    FillHole& hole = holes[k];
    const std::uint32_t i = hole.index, x = i % w;
    if (x + 1 < w)
      right = coverage[i + 1] ? std::int32_t(i + 1) : right;
    else
      right = kNone;
    hole.candidate[1] = right;
    if (i + w < n)
      down[x] = coverage[i + w] ? std::int32_t(i + w) : down[x];
    else
      down[x] = kNone;
    hole.candidate[3] = down[x];
  }
}

// Decides one hole from its candidates (spec.md 5.4, step 2).
void decide(FillHole& hole, const RgbImage& image, const std::vector<std::uint16_t>& labels) {
  const std::uint32_t w = std::uint32_t(image.width);
  const std::uint32_t x = hole.index % w, y = hole.index / w;
  const std::int32_t* c = hole.candidate;
  std::uint32_t distance[4] = {0, 0, 0, 0};
  if (c[0] != kNone) distance[0] = x - std::uint32_t(c[0]) % w;
  if (c[1] != kNone) distance[1] = std::uint32_t(c[1]) % w - x;
  if (c[2] != kNone) distance[2] = y - std::uint32_t(c[2]) / w;
  if (c[3] != kNone) distance[3] = std::uint32_t(c[3]) / w - y;
  auto label = [&](int k) { return labels[std::size_t(c[k])]; };
  // A crack: covered pixels of one surface close on both sides, along the
  // row or the column. It closes with that surface, even when the other
  // direction would reach a farther one.
  bool use[4] = {false, false, false, false};
  std::uint16_t farthest = 0xFFFF;
  for (int pair = 0; pair < 2; ++pair) {
    const int p = 2 * pair, q = p + 1;
    if (c[p] == kNone || c[q] == kNone || distance[p] + distance[q] > kCrackSpan) continue;
    const std::uint16_t lp = label(p), lq = label(q);
    if (!same_surface(lp, lq)) continue;
    const std::uint16_t far = lp < lq ? lp : lq;
    if (far < farthest) farthest = far;
    use[p] = use[q] = true;
  }
  const bool crack = use[0] || use[2];
  if (use[0] && use[2]) {
    // Two cracks crossing: keep the pair(s) on the farther surface.
    for (int k = 0; k < 4; ++k) use[k] = same_surface(label(k), farthest);
  }
  if (!crack) {
    // A disocclusion: only the farthest surface in sight may fill it.
    for (int k = 0; k < 4; ++k)
      if (c[k] != kNone && label(k) < farthest) farthest = label(k);
    for (int k = 0; k < 4; ++k) use[k] = c[k] != kNone && same_surface(label(k), farthest);
  }
  if (!(use[0] || use[1] || use[2] || use[3])) return;
  std::uint32_t sum[3] = {0, 0, 0}, total = 0;
  for (int k = 0; k < 4; ++k) {
    if (!use[k]) continue;
    // Inverse distance: the nearer side of a surface counts more.
    const std::uint32_t weight = 65536u / distance[k];
    const std::uint8_t* px = &image.pixels[std::size_t(c[k]) * 3];
    for (int ch = 0; ch < 3; ++ch) sum[ch] += weight * px[ch];
    total += weight;
  }
  for (int ch = 0; ch < 3; ++ch) hole.rgb[ch] = std::uint8_t((sum[ch] + total / 2) / total);
  hole.label = farthest;
  hole.filled = 1;
}

}  // namespace

FillStats fill_holes(RgbImage& image, std::vector<std::uint8_t>& coverage,
                     std::vector<std::uint16_t>& labels) {
  FillScratch scratch;
  return fill_holes(image, coverage, labels, scratch);
}

FillStats fill_holes(RgbImage& image, std::vector<std::uint8_t>& coverage, std::vector<std::uint16_t>& labels,
                     FillScratch& scratch) {
  FillStats stats;
  std::vector<FillHole>& holes = scratch.holes;
  collect_holes(coverage, holes);
  stats.holes = holes.size();
  if (holes.empty() || holes.size() == coverage.size())
    return stats;  // nothing to do, or nothing to fill from
  while (!holes.empty()) {
    ++stats.rounds;
    // Every hole of this pass is decided from the coverage before it, then
    // committed together, so the result does not depend on the order.
    find_candidates(coverage, image.width, image.height, holes, scratch);
    for (FillHole& hole : holes) decide(hole, image, labels);
    std::size_t kept = 0;
    for (const FillHole& hole : holes) {
      if (!hole.filled) {
        holes[kept++] = hole;  // in raster order still, for the next pass
        continue;
      }
      coverage[hole.index] = 1;
      labels[hole.index] = hole.label;
      std::memcpy(&image.pixels[std::size_t(hole.index) * 3], hole.rgb, 3);
    }
    if (kept == holes.size()) break;  // cannot happen while something is covered; kept as a guard
    holes.resize(kept);
  }
  return stats;
}

}  // namespace mm::core
