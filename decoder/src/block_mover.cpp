#include "block_mover.h"

#include <algorithm>

#include "mm/bitstream/fixed_point.h"

namespace mm::dec {
namespace {

using bs::kOffsetFracBits;
using bs::kOffsetOne;

struct Placement {
  int src_x0, src_y0, src_x1, src_y1;  // the block's pixels in its source, clipped
  int dx, dy;                          // whole-pixel displacement (rounded)
  int ex, ey;                          // remainder in 1/16 px, in [-8, 7]
};

// Splits a displacement in 1/16 px into a rounded whole part and the rest.
void split(std::int32_t d, int& whole, int& rest) {
  whole = int((d + kOffsetOne / 2) >> kOffsetFracBits);
  rest = int(d - (std::int32_t(whole) << kOffsetFracBits));
}

Placement place(const bs::Block& b, const RgbImage& src, std::uint32_t s) {
  Placement p;
  const int size = 1 << b.size_log2;
  p.src_x0 = b.x;
  p.src_y0 = b.y;
  p.src_x1 = std::min(int(b.x) + size, src.width);
  p.src_y1 = std::min(int(b.y) + size, src.height);
  const std::int32_t qx = b.has_quadratic ? b.quadratic_x : 0, qy = b.has_quadratic ? b.quadratic_y : 0;
  split(bs::trajectory_displacement(b.linear_x, qx, s), p.dx, p.ex);
  split(bs::trajectory_displacement(b.linear_y, qy, s), p.dy, p.ey);
  return p;
}

void splat_nearest(const bs::Block& b, const Placement& p, const RgbImage& src, std::uint32_t weight,
                   DepthOrder order, Canvas& canvas) {
  // Clip the destination rectangle to the frame, in 64 bits: a stream may
  // carry displacements far outside it.
  const std::int64_t x0 = std::max<std::int64_t>(std::int64_t(p.src_x0) + p.dx, 0);
  const std::int64_t y0 = std::max<std::int64_t>(std::int64_t(p.src_y0) + p.dy, 0);
  const std::int64_t x1 = std::min<std::int64_t>(std::int64_t(p.src_x1) + p.dx, canvas.width());
  const std::int64_t y1 = std::min<std::int64_t>(std::int64_t(p.src_y1) + p.dy, canvas.height());
  for (std::int64_t y = y0; y < y1; ++y) {
    const std::uint8_t* row = src.at(int(p.src_x0 + (x0 - p.src_x0 - p.dx)), int(y - p.dy));
    for (std::int64_t x = x0; x < x1; ++x, row += 3)
      canvas.splat(int(x), int(y), row, weight, b.disparity, order);
  }
}

void splat_bilinear(const bs::Block& b, const Placement& p, const RgbImage& src, std::uint32_t weight,
                    DepthOrder order, Canvas& canvas) {
  // Destination pixel X samples the source at X - dx - e/16: between pixel
  // X - dx and its neighbour on the side the remainder points away from.
  const int nx = p.ex > 0 ? -1 : 1, ny = p.ey > 0 ? -1 : 1;
  const std::uint32_t fx = std::uint32_t(p.ex < 0 ? -p.ex : p.ex),
                      fy = std::uint32_t(p.ey < 0 ? -p.ey : p.ey);
  const std::uint32_t w00 = (16 - fx) * (16 - fy), w10 = fx * (16 - fy), w01 = (16 - fx) * fy, w11 = fx * fy;
  const std::int64_t x0 = std::max<std::int64_t>(std::int64_t(p.src_x0) + p.dx, 0);
  const std::int64_t y0 = std::max<std::int64_t>(std::int64_t(p.src_y0) + p.dy, 0);
  const std::int64_t x1 = std::min<std::int64_t>(std::int64_t(p.src_x1) + p.dx, canvas.width());
  const std::int64_t y1 = std::min<std::int64_t>(std::int64_t(p.src_y1) + p.dy, canvas.height());
  for (std::int64_t y = y0; y < y1; ++y) {
    const int sy = int(y - p.dy), sy2 = std::clamp(sy + ny, 0, src.height - 1);
    for (std::int64_t x = x0; x < x1; ++x) {
      const int sx = int(x - p.dx), sx2 = std::clamp(sx + nx, 0, src.width - 1);
      const std::uint8_t *a = src.at(sx, sy), *bb = src.at(sx2, sy), *c = src.at(sx, sy2),
                         *d = src.at(sx2, sy2);
      std::uint8_t rgb[3];
      for (int k = 0; k < 3; ++k)
        rgb[k] = std::uint8_t((w00 * a[k] + w10 * bb[k] + w01 * c[k] + w11 * d[k] + 128) >> 8);
      canvas.splat(int(x), int(y), rgb, weight, b.disparity, order);
    }
  }
}

}  // namespace

FrameParams arc_params(std::uint32_t t) {
  FrameParams f;
  const std::uint32_t w1 = std::clamp<std::uint32_t>((t + 128) >> 8, 1, bs::kWeightOne - 1);
  f.sources[0] = {t, bs::kWeightOne - w1};
  f.sources[1] = {bs::kTOne - t, w1};
  return f;
}

void move_blocks(const bs::Face& face, std::span<const RgbImage* const> sources, const FrameParams& params,
                 Resampling resampling, DepthOrder order, Canvas& canvas) {
  for (const bs::Block& b : face.blocks) {
    if (b.source >= sources.size() || b.source >= 3) continue;
    const RgbImage& src = *sources[b.source];
    if (b.x >= src.width || b.y >= src.height) continue;
    const SourceParams& sp = params.sources[b.source];
    const Placement p = place(b, src, sp.s);
    if (resampling == Resampling::bilinear && (p.ex != 0 || p.ey != 0))
      splat_bilinear(b, p, src, sp.weight, order, canvas);
    else
      splat_nearest(b, p, src, sp.weight, order, canvas);
  }
}

}  // namespace mm::dec
