// What the GEOM coder and decoder both track while they walk a node's
// quadtree (spec.md 4.8): the adaptive contexts, and the leaf that last
// covered each column and each row, which gives every node its left, top
// and top-right neighbours for the split contexts and the plane predictor.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "mm/bitstream/arith_coder.h"
#include "mm/bitstream/node_geometry.h"

namespace mm::bs::geometry {

inline constexpr int kDisparityClasses = 6, kGradientClasses = 3;

struct Contexts {
  ArithContext split[kMaxBlockLog2][3];
  ArithContext present[3];
  SignedContexts disparity[kDisparityClasses];
  SignedContexts gradient_x[kGradientClasses], gradient_y[kGradientClasses];
};

struct Leaf {
  std::int8_t size_log2 = -1;  // -1: no leaf has covered this row or column yet
  bool present = false;
  std::int32_t disparity = 0, gradient_x = 0, gradient_y = 0;
  std::int64_t anchor_x = 0, anchor_y = 0;
};

struct Prediction {
  std::int32_t disparity = 0, gradient_x = 0, gradient_y = 0;
  int disparity_class = 0;
};

inline int gradient_class(int size_log2) {
  return size_log2 <= 3 ? 0 : (size_log2 <= 5 ? 1 : 2);
}

class Neighbours {
 public:
  Neighbours(std::uint32_t width, std::uint32_t height)
      : width_(width), height_(height), above_(width), left_(height) {}

  const Leaf* left(std::uint32_t y) const { return left_[y].size_log2 >= 0 ? &left_[y] : nullptr; }
  const Leaf* above(std::uint32_t x) const { return above_[x].size_log2 >= 0 ? &above_[x] : nullptr; }
  const Leaf* above_right(std::uint32_t x, int size_log2) const {
    const std::uint64_t xr = std::uint64_t(x) + (1u << size_log2);
    return xr < width_ ? above(std::uint32_t(xr)) : nullptr;
  }

  int split_context(std::uint32_t x, std::uint32_t y, int size_log2) const {
    const Leaf *l = left(y), *t = above(x);
    return (l && l->size_log2 < size_log2) + (t && t->size_log2 < size_log2);
  }
  int present_context(std::uint32_t x, std::uint32_t y) const {
    const Leaf *l = left(y), *t = above(x);
    return (l && !l->present) + (t && !t->present);
  }

  // The plane predicted for a block at (x, y, size_log2) with anchor (ax, ay):
  // the present neighbours' planes extrapolated to the anchor, their median
  // (three), mean (two) or the one; with none, the previous block's plane.
  Prediction predict(std::uint32_t x, std::uint32_t y, int size_log2, std::int64_t ax,
                     std::int64_t ay) const {
    const Leaf* candidates[3] = {left(y), above(x), above_right(x, size_log2)};
    std::int32_t d[3], gx[3], gy[3];
    int n = 0;
    for (const Leaf* c : candidates) {
      if (!c || !c->present) continue;
      d[n] = plane_disparity(c->disparity, c->gradient_x, c->gradient_y, c->anchor_x, c->anchor_y, ax, ay);
      gx[n] = c->gradient_x;
      gy[n] = c->gradient_y;
      ++n;
    }
    Prediction p;
    if (n == 0) {
      p.disparity = previous_.disparity;
      p.gradient_x = previous_.gradient_x;
      p.gradient_y = previous_.gradient_y;
      p.disparity_class = 0;
      return p;
    }
    p.disparity = combine(d, n);
    p.gradient_x = combine(gx, n);
    p.gradient_y = combine(gy, n);
    if (n == 1) {
      p.disparity_class = 1;
    } else {
      const std::int32_t spread = *std::max_element(d, d + n) - *std::min_element(d, d + n);
      p.disparity_class = spread <= 2 ? 2 : (spread <= 16 ? 3 : (spread <= 128 ? 4 : 5));
    }
    return p;
  }

  // A leaf now covers [x, x + size) x [y, y + size) (clipped to the image).
  void record(std::uint32_t x, std::uint32_t y, int size_log2, bool present, const Block* block,
              std::int64_t ax, std::int64_t ay) {
    Leaf leaf;
    leaf.size_log2 = std::int8_t(size_log2);
    leaf.present = present;
    if (present) {
      leaf.disparity = block->disparity;
      leaf.gradient_x = block->gradient_x;
      leaf.gradient_y = block->gradient_y;
      leaf.anchor_x = ax;
      leaf.anchor_y = ay;
      previous_ = leaf;
    }
    const std::uint32_t size = 1u << size_log2;
    std::fill(above_.begin() + x, above_.begin() + std::min(width_, x + size), leaf);
    std::fill(left_.begin() + y, left_.begin() + std::min(height_, y + size), leaf);
  }

 private:
  static std::int32_t combine(const std::int32_t* v, int n) {
    if (n == 1) return v[0];
    // Arithmetic shift: floor of the mean.
    if (n == 2) return std::int32_t((std::int64_t(v[0]) + v[1]) >> 1);
    return std::max(std::min(v[0], v[1]), std::min(std::max(v[0], v[1]), v[2]));
  }

  std::uint32_t width_, height_;
  std::vector<Leaf> above_, left_;
  Leaf previous_;  // the last present block in coding order (all zero before the first)
};

}  // namespace mm::bs::geometry
