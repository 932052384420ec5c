// The frame being composited, as one layer per source (spec.md 5.3). Each
// source's blocks are drawn into its own layer in list order, later blocks
// over earlier ones, so drawing a block row is a plain copy. The layers are
// then merged per pixel: where several sources see one surface their colours
// blend by weight; otherwise the nearest surface wins, which is how a pixel
// hidden from one source is taken from the source that sees it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "mm/common/image.h"

namespace mm::core {

// Two disparities belong to one surface when they differ by at most 1/16 of
// the larger plus a small absolute margin (for surfaces near infinity).
inline bool same_surface(std::uint16_t a, std::uint16_t b) {
  const std::uint32_t hi = a > b ? a : b, lo = a > b ? b : a;
  return hi - lo <= (hi >> 4) + 16;
}

inline constexpr int kMaxSources = 3;

struct Layer {
  std::vector<std::uint8_t> rgb;
  std::vector<std::uint16_t> label;
  std::vector<std::uint8_t> covered;
};

// Where a layer's pixel (x, y) lives, for a drawing loop that keeps the
// pointers in registers (going through the vectors, every byte store would
// make the compiler reload them).
struct LayerPointers {
  std::uint8_t* rgb;
  std::uint16_t* label;
  std::uint8_t* covered;
  std::size_t width;
  std::size_t at(std::int64_t x, std::int64_t y) const { return std::size_t(y) * width + std::size_t(x); }
};

class Canvas {
 public:
  void reset(int width, int height, int sources);
  // reset() in parts: size the layers (their coverage undefined), then
  // clear the coverage of bands of rows [y0, y1), from any threads.
  void size(int width, int height, int sources);
  void clear_rows(int y0, int y1);
  int width() const { return width_; }
  int height() const { return height_; }
  int sources() const { return sources_; }

  // Overwrites `n` pixels of a row of layer `s` from (x, y); the caller has
  // clipped the run to the frame.
  void put_run(int s, int x, int y, int n, const std::uint8_t* rgb, std::uint16_t label) {
    const std::size_t i = std::size_t(y) * std::size_t(width_) + std::size_t(x);
    Layer& l = layers_[std::size_t(s)];
    std::memcpy(&l.rgb[i * 3], rgb, std::size_t(n) * 3);
    for (int k = 0; k < n; ++k) l.label[i + std::size_t(k)] = label;
    std::memset(&l.covered[i], 1, std::size_t(n));
  }

  // The same, for a caller that writes the run's 3 * n colour bytes itself
  // into the returned pointer.
  std::uint8_t* run(int s, int x, int y, int n, std::uint16_t label) {
    const std::size_t i = std::size_t(y) * std::size_t(width_) + std::size_t(x);
    Layer& l = layers_[std::size_t(s)];
    std::fill_n(&l.label[i], std::size_t(n), label);
    std::memset(&l.covered[i], 1, std::size_t(n));
    return &l.rgb[i * 3];
  }
  LayerPointers pointers(int s) {
    Layer& l = layers_[std::size_t(s)];
    return {l.rgb.data(), l.label.data(), l.covered.data(), std::size_t(width_)};
  }

  // Merges the layers into `out` with per-source weights (1/256 each),
  // leaving the merged coverage and labels for the hole fill. Uncovered
  // pixels are black. Returns the number of uncovered pixels.
  std::size_t resolve(const std::uint32_t* weights, RgbImage& out);
  // The same in parts: size `out` once, then merge bands of rows [y0, y1)
  // (from any threads, bands apart), summing what they return.
  void prepare_output(RgbImage& out) const;
  std::size_t resolve_rows(const std::uint32_t* weights, RgbImage& out, int y0, int y1);

  std::vector<std::uint8_t>& coverage() { return coverage_; }
  std::vector<std::uint16_t>& labels() { return labels_; }
  const Layer& layer(int s) const { return layers_[std::size_t(s)]; }

 private:
  int width_ = 0, height_ = 0, sources_ = 0;
  Layer layers_[kMaxSources];
  std::vector<std::uint8_t> coverage_;
  std::vector<std::uint16_t> labels_;
};

}  // namespace mm::core
