#include "mm/bitstream/node_geometry.h"

#include <algorithm>
#include <unordered_map>
#include <unordered_set>

#include "geometry_contexts.h"
#include "mm/bitstream/block_list.h"
#include "mm/bitstream/byte_io.h"

namespace mm::bs {
namespace {

using geometry::Contexts;
using geometry::gradient_class;
using geometry::Neighbours;
using geometry::Prediction;

// The fixed part of a GEOM payload: node_id, max_block_log2,
// precision_shift, block_count.
constexpr std::size_t kGeometryHeader = 10;

// The residual (in steps of 2^shift) that brings `pred` nearest `target`
// while the result stays in [lo, hi].
std::int64_t quantised_residual(std::int64_t target, std::int64_t pred, int shift, std::int64_t lo,
                                std::int64_t hi) {
  const std::int64_t step = std::int64_t(1) << shift;
  std::int64_t r = floor_div(2 * (target - pred) + step, 2 * step);
  // The residuals that keep the value in [lo, hi]: ceil((lo - pred) / step)
  // up to floor((hi - pred) / step).
  r = std::clamp(r, -floor_div(pred - lo, step), floor_div(hi - pred, step));
  return std::clamp<std::int64_t>(r, -kArithMaxSe, kArithMaxSe);
}

std::uint64_t node_key(std::uint32_t x, std::uint32_t y, int size_log2) {
  return (std::uint64_t(x) << 36) | (std::uint64_t(y) << 8) | std::uint64_t(size_log2);
}

class GeometryWriter {
 public:
  GeometryWriter(const NodeGeometry& g, std::uint32_t width, std::uint32_t height)
      : g_(g), width_(width), height_(height), neighbours_(width, height) {
    for (std::size_t i = 0; i < g.blocks.size(); ++i) {
      const Block& b = g.blocks[i];
      leaves_.emplace(node_key(b.x, b.y, b.size_log2), i);
      for (int l = b.size_log2 + 1; l <= g.max_block_log2; ++l) {
        const std::uint32_t mask = ~((1u << l) - 1);
        inner_.insert(node_key(b.x & mask, b.y & mask, l));
      }
    }
  }

  std::vector<std::uint8_t> run(NodeGeometry* decoded) {
    decoded_ = decoded;
    if (decoded_) {
      *decoded_ = g_;
      decoded_->blocks.clear();
    }
    const std::uint32_t root = 1u << g_.max_block_log2;
    for (std::uint32_t y = 0; y < height_; y += root)
      for (std::uint32_t x = 0; x < width_; x += root) node(x, y, g_.max_block_log2);
    if (decoded_) sort_into_drawing_order(decoded_->blocks, g_.max_block_log2);
    return coder_.finish();
  }

 private:
  void node(std::uint32_t x, std::uint32_t y, int log2) {
    if (x >= width_ || y >= height_) return;
    const std::uint64_t key = node_key(x, y, log2);
    if (log2 > 0) {
      const bool split = inner_.contains(key);
      coder_.bit(ctx_.split[log2 - 1][neighbours_.split_context(x, y, log2)], split);
      if (split) {
        const std::uint32_t half = 1u << (log2 - 1);
        node(x, y, log2 - 1);
        node(x + half, y, log2 - 1);
        node(x, y + half, log2 - 1);
        node(x + half, y + half, log2 - 1);
        return;
      }
    }
    const auto leaf = leaves_.find(key);
    const bool present = leaf != leaves_.end();
    coder_.bit(ctx_.present[neighbours_.present_context(x, y)], present);
    Block b;
    b.x = std::uint16_t(x);
    b.y = std::uint16_t(y);
    b.size_log2 = std::uint8_t(log2);
    const std::int64_t ax = block_anchor_x(b, width_), ay = block_anchor_y(b, height_);
    if (present) {
      const Block& target = g_.blocks[leaf->second];
      const Prediction p = neighbours_.predict(x, y, log2, ax, ay);
      const int shift = g_.precision_shift;
      const std::int64_t rd = quantised_residual(target.disparity, p.disparity, shift, 0, kMaxDisparity);
      coder_.se(ctx_.disparity[p.disparity_class], std::int32_t(rd));
      b.disparity = b.parallax = std::uint16_t(p.disparity + (rd << shift));
      if (log2 >= kGradientMinLog2) {
        const int c = gradient_class(log2), gs = gradient_shift(shift, log2);
        const std::int64_t rx =
            quantised_residual(target.gradient_x, p.gradient_x, gs, -kMaxGradient, kMaxGradient);
        const std::int64_t ry =
            quantised_residual(target.gradient_y, p.gradient_y, gs, -kMaxGradient, kMaxGradient);
        coder_.se(ctx_.gradient_x[c], std::int32_t(rx));
        coder_.se(ctx_.gradient_y[c], std::int32_t(ry));
        b.gradient_x = std::int32_t(p.gradient_x + (rx << gs));
        b.gradient_y = std::int32_t(p.gradient_y + (ry << gs));
      }
      if (decoded_) decoded_->blocks.push_back(b);
    }
    neighbours_.record(x, y, log2, present, &b, ax, ay);
  }

  const NodeGeometry& g_;
  std::uint32_t width_, height_;
  std::unordered_map<std::uint64_t, std::size_t> leaves_;
  std::unordered_set<std::uint64_t> inner_;  // nodes with a block below them
  Neighbours neighbours_;
  Contexts ctx_;
  ArithEncoder coder_;
  NodeGeometry* decoded_ = nullptr;
};

class GeometryReader {
 public:
  GeometryReader(const std::uint8_t* data, std::size_t size, std::uint32_t width, std::uint32_t height,
                 std::uint32_t block_count, NodeGeometry& g)
      : decoder_(data, size),
        width_(width),
        height_(height),
        block_count_(block_count),
        g_(g),
        neighbours_(width, height) {}

  bool run(std::string& why) {
    const std::uint32_t root = 1u << g_.max_block_log2;
    for (std::uint32_t y = 0; y < height_ && ok(); y += root)
      for (std::uint32_t x = 0; x < width_ && ok(); x += root) node(x, y, g_.max_block_log2);
    if (!why_.empty()) return why = why_, false;
    if (!decoder_.ok() || !decoder_.finish()) return why = decoder_.error(), false;
    if (g_.blocks.size() != block_count_)
      return why = "geometry holds " + std::to_string(g_.blocks.size()) + " blocks, header says " +
                   std::to_string(block_count_),
             false;
    return true;
  }

 private:
  bool ok() const { return why_.empty() && decoder_.ok(); }

  void node(std::uint32_t x, std::uint32_t y, int log2) {
    if (x >= width_ || y >= height_ || !ok()) return;
    if (log2 > 0 && decoder_.bit(ctx_.split[log2 - 1][neighbours_.split_context(x, y, log2)])) {
      const std::uint32_t half = 1u << (log2 - 1);
      node(x, y, log2 - 1);
      node(x + half, y, log2 - 1);
      node(x, y + half, log2 - 1);
      node(x + half, y + half, log2 - 1);
      return;
    }
    const bool present = decoder_.bit(ctx_.present[neighbours_.present_context(x, y)]);
    Block b;
    b.x = std::uint16_t(x);
    b.y = std::uint16_t(y);
    b.size_log2 = std::uint8_t(log2);
    const std::int64_t ax = block_anchor_x(b, width_), ay = block_anchor_y(b, height_);
    if (present) {
      if (g_.blocks.size() >= block_count_) {
        why_ = "geometry has more blocks than its block_count";
        return;
      }
      const Prediction p = neighbours_.predict(x, y, log2, ax, ay);
      const int shift = g_.precision_shift;
      const std::int64_t d =
          std::int64_t(p.disparity) +
          std::int64_t(decoder_.se(ctx_.disparity[p.disparity_class])) * (std::int64_t(1) << shift);
      std::int64_t gx = 0, gy = 0;
      if (log2 >= kGradientMinLog2) {
        const int c = gradient_class(log2);
        const std::int64_t step = std::int64_t(1) << gradient_shift(shift, log2);
        gx = std::int64_t(p.gradient_x) + std::int64_t(decoder_.se(ctx_.gradient_x[c])) * step;
        gy = std::int64_t(p.gradient_y) + std::int64_t(decoder_.se(ctx_.gradient_y[c])) * step;
      }
      if (!decoder_.ok()) return;
      if (d < 0 || d > kMaxDisparity || gx < -kMaxGradient || gx > kMaxGradient || gy < -kMaxGradient ||
          gy > kMaxGradient) {
        why_ = "geometry block at (" + std::to_string(x) + ", " + std::to_string(y) +
               ") has a plane out of range";
        return;
      }
      b.disparity = b.parallax = std::uint16_t(d);
      b.gradient_x = std::int32_t(gx);
      b.gradient_y = std::int32_t(gy);
      g_.blocks.push_back(b);
    }
    neighbours_.record(x, y, log2, present, &b, ax, ay);
  }

  ArithDecoder decoder_;
  std::uint32_t width_, height_, block_count_;
  NodeGeometry& g_;
  Neighbours neighbours_;
  Contexts ctx_;
  std::string why_;
};

}  // namespace

std::vector<std::uint8_t> write_geometry(const NodeGeometry& g, std::uint32_t width, std::uint32_t height,
                                         NodeGeometry* decoded) {
  ByteWriter w;
  w.u32(g.node_id);
  w.u8(g.max_block_log2);
  w.u8(g.precision_shift);
  w.u32(std::uint32_t(g.blocks.size()));
  w.bytes(GeometryWriter(g, width, height).run(decoded));
  return std::move(w.data());
}

bool read_geometry(const std::uint8_t* data, std::size_t size, std::uint32_t width, std::uint32_t height,
                   std::uint32_t node_count, NodeGeometry& g, std::string& error) {
  g = NodeGeometry{};
  ByteReader r(data, size);
  g.node_id = r.u32();
  g.max_block_log2 = std::uint8_t(r.u8());
  g.precision_shift = std::uint8_t(r.u8());
  const std::uint32_t block_count = r.u32();
  if (!r.ok() || size < kGeometryHeader) return error = "geometry header is truncated", false;
  if (g.node_id >= node_count)
    return error = "geometry names node " + std::to_string(g.node_id) + ", which does not exist", false;
  if (g.max_block_log2 > kMaxBlockLog2) return error = "geometry max_block_log2 exceeds 8", false;
  if (g.precision_shift > kMaxPrecisionShift) return error = "geometry precision_shift exceeds 15", false;
  if (std::uint64_t(block_count) > std::uint64_t(width) * height)
    return error = "geometry block_count " + std::to_string(block_count) + " exceeds the node's pixels",
           false;
  // An arithmetic-coded flag can take far less than a bit, so the payload's
  // size does not bound the count: reserve modestly and let the table grow
  // with what is actually decoded.
  g.blocks.reserve(std::min<std::size_t>(block_count, 1u << 16));
  if (!GeometryReader(r.position(), r.remaining(), width, height, block_count, g).run(error)) return false;
  sort_into_drawing_order(g.blocks, g.max_block_log2);
  return true;
}

}  // namespace mm::bs
