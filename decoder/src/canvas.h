// The frame being composited: per pixel a weighted colour sum, the weight, a
// disparity label and whether anything has landed there (the coverage mask).
// spec.md 5.3 defines the splat rule this implements.
#pragma once

#include <cstdint>
#include <vector>

#include "mm/image.h"

namespace mm::dec {

// Two disparities belong to one surface when they differ by at most 1/16 of
// the larger plus a small absolute margin (for surfaces near infinity).
inline bool same_surface(std::uint16_t a, std::uint16_t b) {
  const std::uint32_t hi = a > b ? a : b, lo = a > b ? b : a;
  return hi - lo <= (hi >> 4) + 16;
}

enum class DepthOrder {
  painter,  // later splats win unless on the same surface (the codec)
  zbuffer,  // nearer splats win (reference modes and the priority check)
};

class Canvas {
 public:
  void reset(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }

  // Adds one sample; the caller has clipped (x, y) to the frame.
  void splat(int x, int y, const std::uint8_t* rgb, std::uint32_t weight, std::uint16_t disparity,
             DepthOrder order = DepthOrder::painter) {
    const std::size_t i = std::size_t(y) * std::size_t(width_) + std::size_t(x);
    if (covered_[i]) {
      if (same_surface(disparity, label_[i])) {
        accumulate(i, rgb, weight);
        if (disparity > label_[i]) label_[i] = disparity;
        return;
      }
      if (order == DepthOrder::zbuffer && disparity < label_[i]) return;
    }
    covered_[i] = 1;
    label_[i] = disparity;
    sum_[i * 3 + 0] = rgb[0] * weight;
    sum_[i * 3 + 1] = rgb[1] * weight;
    sum_[i * 3 + 2] = rgb[2] * weight;
    weight_[i] = weight;
  }

  // Rounds each covered pixel's weighted mean into `out`; uncovered pixels
  // are left black. Returns the number of uncovered pixels.
  std::size_t resolve(RgbImage& out) const;

  const std::vector<std::uint8_t>& coverage() const { return covered_; }
  const std::vector<std::uint16_t>& labels() const { return label_; }
  // The hole fill extends coverage and labels in place after resolve().
  std::vector<std::uint8_t>& coverage() { return covered_; }
  std::vector<std::uint16_t>& labels() { return label_; }

 private:
  // Caps the weight so the colour sums (<= 255 * weight) stay inside 32 bits
  // whatever a stream does; spec.md 5.3 states the cap.
  static constexpr std::uint32_t kMaxWeight = 1u << 24;

  void accumulate(std::size_t i, const std::uint8_t* rgb, std::uint32_t weight) {
    if (weight_[i] + weight > kMaxWeight) return;
    sum_[i * 3 + 0] += rgb[0] * weight;
    sum_[i * 3 + 1] += rgb[1] * weight;
    sum_[i * 3 + 2] += rgb[2] * weight;
    weight_[i] += weight;
  }

  int width_ = 0, height_ = 0;
  std::vector<std::uint32_t> sum_;
  std::vector<std::uint32_t> weight_;
  std::vector<std::uint16_t> label_;
  std::vector<std::uint8_t> covered_;
};

}  // namespace mm::dec
