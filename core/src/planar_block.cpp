#include "mm/core/planar_block.h"

#include <algorithm>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "mm/bitstream/node_geometry.h"

namespace mm::core {
namespace {

using bs::floor_div;

// Points further out than this (1/16 px, 2^26 px) are not drawn: it keeps
// every later product inside 64 bits.
constexpr std::int64_t kMaxPosition = std::int64_t(1) << 30;
constexpr std::int64_t kMaxLabel8 = (std::int64_t(1) << 24) - 1;  // 65535.996 in 2^-8 steps
constexpr std::int64_t kMaxLabelSlope = std::int64_t(1) << 40;

struct Projected {
  std::int64_t x = 0, y = 0;  // 1/16 px
  std::int64_t label8 = 0;    // disparity in the view, 2^-8 steps
};

// Point (x, y) (1/16 px) of the source with disparity d, seen in the view.
bool project(const bs::ProjectiveParams& p, std::int64_t x, std::int64_t y, std::int64_t d, Projected& out) {
  std::int64_t q[3];
  for (int i = 0; i < 3; ++i)
    q[i] = p.m[3 * i] * x + p.m[3 * i + 1] * y + p.m[3 * i + 2] * bs::kOffsetOne + p.e[i] * d;
  if (q[2] <= 0) return false;
  out.x = floor_div(2 * bs::kOffsetOne * q[0] + q[2], 2 * q[2]);
  out.y = floor_div(2 * bs::kOffsetOne * q[1] + q[2], 2 * q[2]);
  if (out.x < -kMaxPosition || out.x > kMaxPosition || out.y < -kMaxPosition || out.y > kMaxPosition)
    return false;
  // q[2] is 2^32 z_view / z_source for params of natural scale, so this is
  // the disparity the point has in the view's camera, in the source's units.
  out.label8 = std::min(floor_div(d << 40, q[2]), kMaxLabel8);
  return true;
}

std::int64_t round_div(std::int64_t n, std::int64_t d) {
  return floor_div(2 * n + d, 2 * d);
}

std::int64_t abs64(std::int64_t v) {
  return v < 0 ? -v : v;
}

}  // namespace

bool planar_warp(const bs::Block& b, int width, int height, const bs::ProjectiveParams& params,
                 PlanarWarp& w) {
  const int size = 1 << b.size_log2;
  const std::int64_t x1 = std::min(int(b.x) + size, width), y1 = std::min(int(b.y) + size, height);
  w.anchor_x = (std::int64_t(b.x) + x1) * 8;
  w.anchor_y = (std::int64_t(b.y) + y1) * 8;
  w.half_x = (x1 - b.x) * 8;
  w.half_y = (y1 - b.y) * 8;
  const auto plane = [&](std::int64_t x, std::int64_t y) {
    return bs::plane_disparity(b.disparity, b.gradient_x, b.gradient_y, w.anchor_x, w.anchor_y, x, y);
  };
  Projected c, xp, xm, yp, ym;
  const std::int64_t ax = w.anchor_x, ay = w.anchor_y, hx = w.half_x, hy = w.half_y;
  if (!project(params, ax, ay, plane(ax, ay), c) || !project(params, ax + hx, ay, plane(ax + hx, ay), xp) ||
      !project(params, ax - hx, ay, plane(ax - hx, ay), xm) ||
      !project(params, ax, ay + hy, plane(ax, ay + hy), yp) ||
      !project(params, ax, ay - hy, plane(ax, ay - hy), ym))
    return false;
  w.p0x = c.x;
  w.p0y = c.y;
  w.span_xx = xp.x - xm.x;
  w.span_xy = xp.y - xm.y;
  w.span_yx = yp.x - ym.x;
  w.span_yy = yp.y - ym.y;
  const std::int64_t lim_x = 2 * kMaxStretch * hx, lim_y = 2 * kMaxStretch * hy;
  if (abs64(w.span_xx) > lim_x || abs64(w.span_xy) > lim_x || abs64(w.span_yx) > lim_y ||
      abs64(w.span_yy) > lim_y)
    return false;
  w.det = w.span_xx * w.span_yy - w.span_yx * w.span_xy;
  if (w.det <= 0) return false;
  w.label_anchor = c.label8;
  w.label_dx = xp.label8 - xm.label8;
  w.label_dy = yp.label8 - ym.label8;
  return true;
}

bool place_planar(const bs::Block& b, int src_width, int src_height, const bs::ProjectiveParams& params,
                  bool bilinear, int width, int height, PlacedBlock& p) {
  PlanarWarp w;
  if (!planar_warp(b, src_width, src_height, params, w)) return false;
  // The inverse of the 2x2 map [span_x / (2 half_x), span_y / (2 half_y)],
  // in 2^-16: source 1/16 px per destination 1/16 px.
  const std::int64_t sx = 2 * w.half_x, sy = 2 * w.half_y;
  const std::int64_t uxx = round_div((sx * w.span_yy) << 16, w.det);
  const std::int64_t uxy = round_div(-(sx * w.span_yx) << 16, w.det);
  const std::int64_t uyx = round_div(-(sy * w.span_xy) << 16, w.det);
  const std::int64_t uyy = round_div((sy * w.span_xx) << 16, w.det);
  if (abs64(uxx) > kMaxSourceStep || abs64(uxy) > kMaxSourceStep || abs64(uyx) > kMaxSourceStep ||
      abs64(uyy) > kMaxSourceStep)
    return false;
  // The destination rectangle: the block's parallelogram (corners
  // p0 +- span_x / 2 +- span_y / 2, here in 1/32 px) with a pixel of margin
  // for the inverse's rounding; pixels whose source falls outside the block
  // are skipped when drawn.
  const std::int64_t ex = abs64(w.span_xx) + abs64(w.span_yx), ey = abs64(w.span_xy) + abs64(w.span_yy);
  const std::int64_t rx0 = std::max<std::int64_t>(floor_div(2 * w.p0x - ex, 32) - 1, 0);
  const std::int64_t rx1 = std::min<std::int64_t>(floor_div(2 * w.p0x + ex, 32) + 2, width);
  const std::int64_t ry0 = std::max<std::int64_t>(floor_div(2 * w.p0y - ey, 32) - 1, 0);
  const std::int64_t ry1 = std::min<std::int64_t>(floor_div(2 * w.p0y + ey, 32) + 2, height);
  if (rx0 >= rx1 || ry0 >= ry1) return false;
  // The label's slope along the destination axes: the source-side slopes
  // (label_dx over the block's width, label_dy over its height) through the
  // inverse map, in 2^-24 label steps per destination 1/16 px.
  const auto slope = [&](std::int64_t ux, std::int64_t uy) {
    const std::int64_t v = round_div(w.label_dx * ux * sy + w.label_dy * uy * sx, sx * sy);
    return std::clamp(v, -kMaxLabelSlope, kMaxLabelSlope);
  };
  const std::int64_t cx = slope(uxx, uyx), cy = slope(uxy, uyy);
  const std::int64_t dx0 = 16 * rx0 + 8 - w.p0x, dy0 = 16 * ry0 + 8 - w.p0y;
  p.x0 = std::int32_t(rx0);
  p.y0 = std::int32_t(ry0);
  p.x1 = std::int32_t(rx1);
  p.y1 = std::int32_t(ry1);
  p.dx = p.dy = 0;
  p.ex = p.ey = 0;
  p.source = b.source;
  p.bilinear = bilinear;
  p.label = b.disparity;
  PlanarPlacement& q = p.planar;
  q.sx = (w.anchor_x << 16) + uxx * dx0 + uxy * dy0;
  q.sy = (w.anchor_y << 16) + uyx * dx0 + uyy * dy0;
  q.sx_step_x = 16 * uxx;
  q.sy_step_x = 16 * uyx;
  q.sx_step_y = 16 * uxy;
  q.sy_step_y = 16 * uyy;
  q.label = (w.label_anchor << 16) + cx * dx0 + cy * dy0;
  q.label_step_x = 16 * cx;
  q.label_step_y = 16 * cy;
  q.src_x0 = std::int64_t(b.x) << kSourcePositionBits;
  q.src_y0 = std::int64_t(b.y) << kSourcePositionBits;
  q.src_x1 = std::min<std::int64_t>(std::int64_t(b.x) + (1 << b.size_log2), src_width) << kSourcePositionBits;
  q.src_y1 = std::min<std::int64_t>(std::int64_t(b.y) + (1 << b.size_log2), src_height)
             << kSourcePositionBits;
  p.warped = true;
  return true;
}

// The steps k >= 0 along a row for which lo <= v + k * step < hi: [first,
// last) (possibly empty), exactly, so the row is drawn without testing each
// pixel.
void inside_range(std::int64_t v, std::int64_t step, std::int64_t lo, std::int64_t hi, std::int64_t& first,
                  std::int64_t& last) {
  if (step == 0) {
    if (v < lo || v >= hi) last = first;
    return;
  }
  std::int64_t a, b;
  if (step > 0) {
    a = -floor_div(v - lo, step);  // ceil((lo - v) / step)
    b = -floor_div(v - hi, step);  // ceil((hi - v) / step)
  } else {
    const std::int64_t down = -step;   // lo <= v - k down <= hi - 1
    a = -floor_div(hi - 1 - v, down);  // ceil((v - hi + 1) / down)
    b = floor_div(v - lo, down) + 1;
  }
  first = std::max(first, a);
  last = std::min(last, b);
}

namespace {

#if defined(__SSE2__)
// One bilinear pixel from the four neighbours' first three bytes, in 16-bit
// lanes (the sum is at most 256 * 255 + 128, as in block_mover's rows). Each
// load takes 4 bytes, so the caller keeps the pointers one byte clear of the
// image's end.
inline void bilinear_pixel_sse2(std::uint8_t* o, const std::uint8_t* a, const std::uint8_t* b,
                                const std::uint8_t* c, const std::uint8_t* d, int w00, int w10, int w01,
                                int w11) {
  const __m128i zero = _mm_setzero_si128();
  auto load = [&](const std::uint8_t* p) {
    std::int32_t v;
    std::memcpy(&v, p, 4);
    return _mm_unpacklo_epi8(_mm_cvtsi32_si128(v), zero);
  };
  const __m128i sum =
      _mm_add_epi16(_mm_add_epi16(_mm_mullo_epi16(load(a), _mm_set1_epi16(std::int16_t(w00))),
                                  _mm_mullo_epi16(load(b), _mm_set1_epi16(std::int16_t(w10)))),
                    _mm_add_epi16(_mm_mullo_epi16(load(c), _mm_set1_epi16(std::int16_t(w01))),
                                  _mm_mullo_epi16(load(d), _mm_set1_epi16(std::int16_t(w11)))));
  const __m128i v = _mm_packus_epi16(_mm_srli_epi16(_mm_add_epi16(sum, _mm_set1_epi16(128)), 8), zero);
  const std::int32_t px = _mm_cvtsi128_si32(v);
  o[0] = std::uint8_t(px);
  o[1] = std::uint8_t(px >> 8);
  o[2] = std::uint8_t(px >> 16);
}
#endif

inline void bilinear_pixel(std::uint8_t* o, const std::uint8_t* a, const std::uint8_t* b,
                           const std::uint8_t* c, const std::uint8_t* d, int fx, int fy) {
  const int w00 = (16 - fx) * (16 - fy), w10 = fx * (16 - fy), w01 = (16 - fx) * fy, w11 = fx * fy;
  for (int k = 0; k < 3; ++k)
    o[k] = std::uint8_t((w00 * a[k] + w10 * b[k] + w01 * c[k] + w11 * d[k] + 128) >> 8);
}

// The row's bilinear samples, from source position (sx, sy) stepping by
// (dx, dy) per pixel, all in 2^-20 px, into n pixels at o.
void bilinear_row(std::uint8_t* o, std::int64_t sx, std::int64_t sy, std::int64_t dx, std::int64_t dy,
                  std::int64_t n, const RgbImage& src) {
  const int w = src.width, h = src.height;
  const std::size_t stride = 3 * std::size_t(w);
  // The 1/16 px position minus half a pixel: between pixel (ix, iy) and its
  // right and lower neighbours, clamped to the image.
  const auto tx_of = [](std::int64_t v) { return (v - (std::int64_t(1) << 19)) >> 16; };
  // Positions are linear along the row, so its ends bound every sample:
  // where all four neighbours of every sample are inside the image (and the
  // 4-byte loads stay clear of its last byte), no clamping is needed.
  const std::int64_t tx0 = tx_of(sx), tx1 = tx_of(sx + (n - 1) * dx);
  const std::int64_t ty0 = tx_of(sy), ty1 = tx_of(sy + (n - 1) * dy);
  const bool interior = std::min(tx0, tx1) >= 0 && (std::max(tx0, tx1) >> 4) + 1 <= w - 1 &&
                        std::min(ty0, ty1) >= 0 && (std::max(ty0, ty1) >> 4) + 1 <= h - 2;
  if (interior) {
    const std::uint8_t* base = src.pixels.data();
    for (std::int64_t k = 0; k < n; ++k, sx += dx, sy += dy, o += 3) {
      const std::int64_t tx = tx_of(sx), ty = tx_of(sy);
      const int fx = int(tx & 15), fy = int(ty & 15);
      const std::uint8_t* a = base + std::size_t(ty >> 4) * stride + 3 * std::size_t(tx >> 4);
#if defined(__SSE2__)
      const int w00 = (16 - fx) * (16 - fy), w10 = fx * (16 - fy), w01 = (16 - fx) * fy, w11 = fx * fy;
      bilinear_pixel_sse2(o, a, a + 3, a + stride, a + stride + 3, w00, w10, w01, w11);
#else
      bilinear_pixel(o, a, a + 3, a + stride, a + stride + 3, fx, fy);
#endif
    }
    return;
  }
  for (std::int64_t k = 0; k < n; ++k, sx += dx, sy += dy, o += 3) {
    const std::int64_t tx = tx_of(sx), ty = tx_of(sy);
    const int fx = int(tx & 15), fy = int(ty & 15);
    const int ix = int(tx >> 4), iy = int(ty >> 4);
    const int x0 = std::clamp(ix, 0, w - 1), x1 = std::clamp(ix + 1, 0, w - 1);
    const int y0 = std::clamp(iy, 0, h - 1), y1 = std::clamp(iy + 1, 0, h - 1);
    bilinear_pixel(o, src.at(x0, y0), src.at(x1, y0), src.at(x0, y1), src.at(x1, y1), fx, fy);
  }
}

void nearest_row(std::uint8_t* o, std::int64_t sx, std::int64_t sy, std::int64_t dx, std::int64_t dy,
                 std::int64_t n, const RgbImage& src) {
  for (std::int64_t k = 0; k < n; ++k, sx += dx, sy += dy, o += 3) {
    const std::uint8_t* s = src.at(int(sx >> kSourcePositionBits), int(sy >> kSourcePositionBits));
    o[0] = s[0];
    o[1] = s[1];
    o[2] = s[2];
  }
}

}  // namespace

void draw_warped(const PlacedBlock& p, int y_lo, int y_hi, const RgbImage& src, const LayerPointers& layer) {
  const PlanarPlacement& q = p.planar;
  for (int y = y_lo; y < y_hi; ++y) {
    const std::int64_t row = y - p.y0;
    const std::int64_t sx0 = q.sx + row * q.sx_step_y, sy0 = q.sy + row * q.sy_step_y;
    std::int64_t first = 0, last = p.x1 - p.x0;
    inside_range(sx0, q.sx_step_x, q.src_x0, q.src_x1, first, last);
    inside_range(sy0, q.sy_step_x, q.src_y0, q.src_y1, first, last);
    if (first >= last) continue;
    const std::size_t i0 = layer.at(p.x0 + int(first), y);
    const std::int64_t sx = sx0 + first * q.sx_step_x, sy = sy0 + first * q.sy_step_x, n = last - first;
    if (p.bilinear)
      bilinear_row(layer.rgb + 3 * i0, sx, sy, q.sx_step_x, q.sy_step_x, n, src);
    else
      nearest_row(layer.rgb + 3 * i0, sx, sy, q.sx_step_x, q.sy_step_x, n, src);
    std::int64_t label = q.label + row * q.label_step_y + first * q.label_step_x;
    for (std::int64_t k = 0; k < n; ++k, label += q.label_step_x) {
      const std::int64_t l = label >> 24;
      layer.label[i0 + std::size_t(k)] = std::uint16_t(l < 0 ? 0 : (l > 65535 ? 65535 : l));
    }
    std::memset(layer.covered + i0, 1, std::size_t(n));
  }
}

}  // namespace mm::core
