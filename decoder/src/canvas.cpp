#include "canvas.h"

#include <algorithm>

namespace mm::dec {

void Canvas::reset(int width, int height) {
  width_ = width;
  height_ = height;
  const std::size_t n = std::size_t(width) * std::size_t(height);
  // assign() keeps capacity, so steady-state decoding does not allocate.
  sum_.assign(n * 3, 0);
  weight_.assign(n, 0);
  label_.assign(n, 0);
  covered_.assign(n, 0);
}

std::size_t Canvas::resolve(RgbImage& out) const {
  if (out.width != width_ || out.height != height_) out = RgbImage(width_, height_);
  std::size_t uncovered = 0;
  const std::size_t n = covered_.size();
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t* px = &out.pixels[i * 3];
    if (!covered_[i]) {
      px[0] = px[1] = px[2] = 0;
      ++uncovered;
      continue;
    }
    // A sum of w * colour with colour <= 255 divided by the sum of w is <= 255.
    const std::uint32_t w = weight_[i], half = w / 2;
    for (int c = 0; c < 3; ++c) px[c] = std::uint8_t((sum_[i * 3 + std::size_t(c)] + half) / w);
  }
  return uncovered;
}

}  // namespace mm::dec
