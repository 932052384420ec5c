// The hole fill of spec.md 5.4 written the way the spec states it: every
// pass finds, for every pixel, the nearest covered pixel in each of the four
// directions. Plain and slow on purpose; the decoder's fill, which visits only
// the holes, must give exactly its bytes (decoder_core_test).
#pragma once

#include <cstdint>
#include <vector>

#include "mm/common/image.h"
#include "mm/core/canvas.h"

namespace mm::test {

inline void fill_holes_reference(RgbImage& image, std::vector<std::uint8_t>& coverage,
                                 std::vector<std::uint16_t>& labels) {
  constexpr std::int64_t kNone = -1;
  constexpr std::int64_t kCrackSpan = 3;
  const std::int64_t w = image.width, h = image.height, n = w * h;
  std::int64_t holes = 0;
  for (std::int64_t i = 0; i < n; ++i) holes += coverage[std::size_t(i)] == 0;
  if (holes == 0 || holes == n) return;
  std::vector<std::uint8_t> filled(static_cast<std::size_t>(n)), rgb(static_cast<std::size_t>(n) * 3);
  std::vector<std::uint16_t> new_label(static_cast<std::size_t>(n));
  while (holes > 0) {
    std::int64_t progress = 0;
    for (std::int64_t i = 0; i < n; ++i) {
      if (coverage[std::size_t(i)]) continue;
      const std::int64_t x = i % w, y = i / w;
      std::int64_t c[4] = {kNone, kNone, kNone, kNone}, dist[4] = {0, 0, 0, 0};
      for (std::int64_t k = x - 1; k >= 0 && c[0] == kNone; --k)
        if (coverage[std::size_t(y * w + k)]) c[0] = y * w + k, dist[0] = x - k;
      for (std::int64_t k = x + 1; k < w && c[1] == kNone; ++k)
        if (coverage[std::size_t(y * w + k)]) c[1] = y * w + k, dist[1] = k - x;
      for (std::int64_t k = y - 1; k >= 0 && c[2] == kNone; --k)
        if (coverage[std::size_t(k * w + x)]) c[2] = k * w + x, dist[2] = y - k;
      for (std::int64_t k = y + 1; k < h && c[3] == kNone; ++k)
        if (coverage[std::size_t(k * w + x)]) c[3] = k * w + x, dist[3] = k - y;
      auto label = [&](int k) { return labels[std::size_t(c[k])]; };
      bool use[4] = {false, false, false, false};
      std::uint16_t farthest = 0xFFFF;
      for (int pair = 0; pair < 2; ++pair) {
        const int p = 2 * pair, q = p + 1;
        if (c[p] == kNone || c[q] == kNone || dist[p] + dist[q] > kCrackSpan) continue;
        if (!core::same_surface(label(p), label(q))) continue;
        farthest = std::min(farthest, std::min(label(p), label(q)));
        use[p] = use[q] = true;
      }
      const bool crack = use[0] || use[2];
      if (use[0] && use[2])
        for (int k = 0; k < 4; ++k) use[k] = core::same_surface(label(k), farthest);
      if (!crack) {
        for (int k = 0; k < 4; ++k)
          if (c[k] != kNone) farthest = std::min(farthest, label(k));
        for (int k = 0; k < 4; ++k) use[k] = c[k] != kNone && core::same_surface(label(k), farthest);
      }
      if (!(use[0] || use[1] || use[2] || use[3])) continue;
      std::uint32_t sum[3] = {0, 0, 0}, total = 0;
      for (int k = 0; k < 4; ++k) {
        if (!use[k]) continue;
        const std::uint32_t wk = 65536u / std::uint32_t(dist[k]);
        for (int ch = 0; ch < 3; ++ch) sum[ch] += wk * image.pixels[std::size_t(c[k] * 3 + ch)];
        total += wk;
      }
      for (int ch = 0; ch < 3; ++ch)
        rgb[std::size_t(i * 3 + ch)] = std::uint8_t((sum[ch] + total / 2) / total);
      filled[std::size_t(i)] = 1;
      new_label[std::size_t(i)] = farthest;
      ++progress;
    }
    for (std::int64_t i = 0; i < n; ++i) {
      if (!filled[std::size_t(i)]) continue;
      filled[std::size_t(i)] = 0;
      coverage[std::size_t(i)] = 1;
      labels[std::size_t(i)] = new_label[std::size_t(i)];
      for (int ch = 0; ch < 3; ++ch) image.pixels[std::size_t(i * 3 + ch)] = rgb[std::size_t(i * 3 + ch)];
    }
    holes -= progress;
    if (progress == 0) break;
  }
}

}  // namespace mm::test
