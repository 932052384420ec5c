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

// False when the block is not drawn (its anchor is behind the camera).
bool place(const bs::Block& b, const RgbImage& src, std::uint8_t motion_model, const SourceParams& sp,
           Placement& p) {
  const int size = 1 << b.size_log2;
  p.src_x0 = b.x;
  p.src_y0 = b.y;
  p.src_x1 = std::min(int(b.x) + size, src.width);
  p.src_y1 = std::min(int(b.y) + size, src.height);
  std::int32_t dx = 0, dy = 0;
  if (!block_displacement(b, src.width, src.height, motion_model, sp, dx, dy)) return false;
  split(dx, p.dx, p.ex);
  split(dy, p.dy, p.ey);
  return true;
}

struct Rect {
  std::int64_t x0, y0, x1, y1;
  bool empty() const { return x0 >= x1 || y0 >= y1; }
};

// The block's destination clipped to the frame, in 64 bits: a stream may
// carry displacements far outside it.
Rect destination(const Placement& p, const Canvas& canvas) {
  return {std::max<std::int64_t>(std::int64_t(p.src_x0) + p.dx, 0),
          std::max<std::int64_t>(std::int64_t(p.src_y0) + p.dy, 0),
          std::min<std::int64_t>(std::int64_t(p.src_x1) + p.dx, canvas.width()),
          std::min<std::int64_t>(std::int64_t(p.src_y1) + p.dy, canvas.height())};
}

void draw_nearest(const bs::Block& b, const Placement& p, const RgbImage& src, Canvas& canvas) {
  const Rect r = destination(p, canvas);
  if (r.empty()) return;
  for (std::int64_t y = r.y0; y < r.y1; ++y)
    canvas.put_run(b.source, int(r.x0), int(y), int(r.x1 - r.x0), src.at(int(r.x0 - p.dx), int(y - p.dy)),
                   b.disparity);
}

void draw_bilinear(const bs::Block& b, const Placement& p, const RgbImage& src, Canvas& canvas) {
  const Rect r = destination(p, canvas);
  if (r.empty()) return;
  // Destination pixel X samples the source at X - dx - e/16: between pixel
  // X - dx and its neighbour on the side the remainder points away from.
  const int nx = p.ex > 0 ? -1 : 1, ny = p.ey > 0 ? -1 : 1;
  const std::uint32_t fx = std::uint32_t(p.ex < 0 ? -p.ex : p.ex),
                      fy = std::uint32_t(p.ey < 0 ? -p.ey : p.ey);
  const std::uint32_t w00 = (16 - fx) * (16 - fy), w10 = fx * (16 - fy), w01 = (16 - fx) * fy, w11 = fx * fy;
  std::uint8_t row[3 << 8];  // a block row is at most 256 pixels (size_log2 <= 8)
  for (std::int64_t y = r.y0; y < r.y1; ++y) {
    const int sy = int(y - p.dy), sy2 = std::clamp(sy + ny, 0, src.height - 1);
    std::uint8_t* o = row;
    for (std::int64_t x = r.x0; x < r.x1; ++x, o += 3) {
      const int sx = int(x - p.dx), sx2 = std::clamp(sx + nx, 0, src.width - 1);
      const std::uint8_t *a = src.at(sx, sy), *bb = src.at(sx2, sy), *c = src.at(sx, sy2),
                         *d = src.at(sx2, sy2);
      for (int k = 0; k < 3; ++k)
        o[k] = std::uint8_t((w00 * a[k] + w10 * bb[k] + w01 * c[k] + w11 * d[k] + 128) >> 8);
    }
    canvas.put_run(b.source, int(r.x0), int(y), int(r.x1 - r.x0), row, b.disparity);
  }
}

}  // namespace

FrameParams arc_params(std::uint32_t t) {
  FrameParams f;
  const std::uint32_t w1 = std::clamp<std::uint32_t>((t + 128) >> 8, 1, bs::kWeightOne - 1);
  f.sources[0].s = t;
  f.sources[0].weight = bs::kWeightOne - w1;
  f.sources[1].s = bs::kTOne - t;
  f.sources[1].weight = w1;
  return f;
}

bool block_displacement(const bs::Block& b, int width, int height, std::uint8_t motion_model,
                        const SourceParams& sp, std::int32_t& dx, std::int32_t& dy) {
  if (motion_model == 1) {
    // The anchor is the centre of the block's pixels (clipped to the
    // image), in 1/16 px.
    const int size = 1 << b.size_log2;
    const std::int64_t x1 = std::min(int(b.x) + size, width), y1 = std::min(int(b.y) + size, height);
    const std::int64_t ax = (std::int64_t(b.x) + x1) * (kOffsetOne / 2);
    const std::int64_t ay = (std::int64_t(b.y) + y1) * (kOffsetOne / 2);
    return bs::projective_displacement(sp.projective, ax, ay, b.parallax, dx, dy);
  }
  const std::int32_t qx = b.has_quadratic ? b.quadratic_x : 0, qy = b.has_quadratic ? b.quadratic_y : 0;
  dx = bs::trajectory_displacement(b.linear_x, qx, sp.s);
  dy = bs::trajectory_displacement(b.linear_y, qy, sp.s);
  return true;
}

FrameParams face_params(const bs::Face& face, std::uint32_t t, const std::vector<bs::ProjectiveParams>* exact,
                        std::uint32_t t2) {
  FrameParams f = arc_params(t);
  if (face.source_count == 3) {
    // Barycentric weights in 1/256, each at least 1, summing to 256.
    const std::uint32_t w1 = std::clamp<std::uint32_t>((t + 128) >> 8, 1, 254);
    const std::uint32_t w2 = std::clamp<std::uint32_t>((t2 + 128) >> 8, 1, 255 - w1);
    f.sources[0].weight = 256 - w1 - w2;
    f.sources[1].weight = w1;
    f.sources[2].weight = w2;
  }
  if (face.motion_model != 1) return f;
  for (int s = 0; s < face.source_count && s < 3; ++s) {
    const auto& e = face.endpoints[std::size_t(s)];
    if (exact && std::size_t(s) < exact->size())
      f.sources[s].projective = (*exact)[std::size_t(s)];
    else
      f.sources[s].projective = bs::blend_projective(e[0], e[1], e[2], t, face.source_count == 3 ? t2 : 0);
  }
  return f;
}

void move_blocks(const bs::Face& face, std::span<const RgbImage* const> sources, const FrameParams& params,
                 Resampling resampling, Canvas& canvas) {
  for (const bs::Block& b : face.blocks) {
    if (b.source >= sources.size() || b.source >= canvas.sources() || b.size_log2 > 8) continue;
    const RgbImage& src = *sources[b.source];
    if (b.x >= src.width || b.y >= src.height) continue;
    const SourceParams& sp = params.sources[b.source];
    Placement p;
    if (!place(b, src, face.motion_model, sp, p)) continue;
    if (resampling == Resampling::bilinear && (p.ex != 0 || p.ey != 0))
      draw_bilinear(b, p, src, canvas);
    else
      draw_nearest(b, p, src, canvas);
  }
}

}  // namespace mm::dec
