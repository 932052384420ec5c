#include "mm/core/planar_block.h"

#include <algorithm>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "mm/bitstream/node_geometry.h"
#include "mm/core/cpu_features.h"
#include "row_ops.h"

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

namespace {

// floor(n / d) for n = n0, n0 + t, n0 + 2t, ... (d > 0), one step at a time
// without dividing: n = q d + r with 0 <= r < d, and t = dq d + dr likewise,
// so each step adds dq to q and dr to r, carrying one when r reaches d.
struct FloorDivSteps {
  std::int64_t q = 0, r = 0;
  void init(std::int64_t n, std::int64_t d) {
    q = floor_div(n, d);
    r = n - q * d;
  }
  void step(std::int64_t dq, std::int64_t dr, std::int64_t d) {
    q += dq;
    r += dr;
    const bool carry = r >= d;
    q += carry;
    r -= carry ? d : 0;
  }
};

// The steps k >= 0 of a row for which lo <= v + k * s < hi, [first, last),
// exactly, row after row as v grows by t: the row is then drawn without
// testing each pixel, and without a division per row. For s > 0 they are
// first = ceil((lo - v) / s) = -floor((v - lo) / s) and last = -floor((v -
// hi) / s); s < 0 is the same on -v, with lo <= v < hi as 1 - hi <= -v < 1 -
// lo.
class RowRange {
 public:
  RowRange(std::int64_t v, std::int64_t s, std::int64_t t, std::int64_t lo, std::int64_t hi) {
    if (s == 0) {
      v_ = v;
      t_ = t;
      lo_ = lo;
      hi_ = hi;
      return;
    }
    if (s < 0) {
      v = -v;
      s = -s;
      t = -t;
      const std::int64_t mirrored_lo = 1 - hi;
      hi = 1 - lo;
      lo = mirrored_lo;
    }
    d_ = s;
    dq_ = floor_div(t, s);
    dr_ = t - dq_ * s;
    first_.init(v - lo, s);
    last_.init(v - hi, s);
  }
  // Narrows [first, last) to this row's range.
  void clip(std::int64_t& first, std::int64_t& last) const {
    if (d_ == 0) {
      if (v_ < lo_ || v_ >= hi_) last = first;
      return;
    }
    first = std::max(first, -first_.q);
    last = std::min(last, -last_.q);
  }
  void next_row() {
    if (d_ == 0) {
      v_ += t_;
      return;
    }
    first_.step(dq_, dr_, d_);
    last_.step(dq_, dr_, d_);
  }

 private:
  std::int64_t d_ = 0, dq_ = 0, dr_ = 0;
  FloorDivSteps first_, last_;
  std::int64_t v_ = 0, t_ = 0, lo_ = 0, hi_ = 0;  // s == 0: the row is all inside or all outside
};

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

}  // namespace

bool planar_row_interior(std::int64_t sx, std::int64_t sy, std::int64_t dx, std::int64_t dy, int n,
                         const RgbImage& src) {
  // Positions are linear along the row, so its ends bound every sample.
  const std::int64_t tx0 = planar_bilinear_t(sx), tx1 = planar_bilinear_t(sx + (n - 1) * dx);
  const std::int64_t ty0 = planar_bilinear_t(sy), ty1 = planar_bilinear_t(sy + (n - 1) * dy);
  return std::min(tx0, tx1) >= 0 && (std::max(tx0, tx1) >> 4) + 1 <= src.width - 1 &&
         std::min(ty0, ty1) >= 0 && (std::max(ty0, ty1) >> 4) + 1 <= src.height - 2;
}

void planar_bilinear_row_scalar(std::uint8_t* o, std::int64_t sx, std::int64_t sy, std::int64_t dx,
                                std::int64_t dy, int n, const RgbImage& src) {
  const int w = src.width, h = src.height;
  const std::size_t stride = 3 * std::size_t(w);
  if (n <= 0) return;
  // Where all four neighbours of every sample are inside the image (and the
  // 4-byte loads stay clear of its last byte), no clamping is needed.
  if (planar_row_interior(sx, sy, dx, dy, n, src)) {
    const std::uint8_t* base = src.pixels.data();
    for (int k = 0; k < n; ++k, sx += dx, sy += dy, o += 3) {
      const std::int64_t tx = planar_bilinear_t(sx), ty = planar_bilinear_t(sy);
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
  for (int k = 0; k < n; ++k, sx += dx, sy += dy, o += 3) {
    const std::int64_t tx = planar_bilinear_t(sx), ty = planar_bilinear_t(sy);
    const int fx = int(tx & 15), fy = int(ty & 15);
    const int ix = int(tx >> 4), iy = int(ty >> 4);
    const int x0 = std::clamp(ix, 0, w - 1), x1 = std::clamp(ix + 1, 0, w - 1);
    const int y0 = std::clamp(iy, 0, h - 1), y1 = std::clamp(iy + 1, 0, h - 1);
    bilinear_pixel(o, src.at(x0, y0), src.at(x1, y0), src.at(x0, y1), src.at(x1, y1), fx, fy);
  }
}

void planar_nearest_row_scalar(std::uint8_t* o, std::int64_t sx, std::int64_t sy, std::int64_t dx,
                               std::int64_t dy, int n, const RgbImage& src) {
  const std::uint8_t* base = src.pixels.data();
  const std::size_t stride = 3 * std::size_t(src.width);
  for (int k = 0; k < n; ++k, sx += dx, sy += dy, o += 3) {
    const std::uint8_t* s =
        base + std::size_t(sy >> kSourcePositionBits) * stride + 3 * std::size_t(sx >> kSourcePositionBits);
    o[0] = s[0];
    o[1] = s[1];
    o[2] = s[2];
  }
}

void planar_labels_scalar(std::uint16_t* out, std::int64_t label, std::int64_t step, int n) {
  for (int k = 0; k < n; ++k, label += step) {
    const std::int64_t l = label >> 24;
    out[k] = std::uint16_t(l < 0 ? 0 : (l > 65535 ? 65535 : l));
  }
}

const PlanarKernels& planar_kernels_scalar() {
  static const PlanarKernels k{planar_nearest_row_scalar, planar_bilinear_row_scalar, planar_labels_scalar};
  return k;
}

const PlanarKernels& planar_kernels_for_cpu() {
#ifdef MM_HAVE_PLANAR_SSE41
  // MMDEC_CPU=scalar clears every flag, and with it AVX2 too.
  if (cpu_flags() & kCpuSse41) return planar_cpu_has_avx2() ? planar_kernels_avx2() : planar_kernels_sse41();
#endif
  return planar_kernels_scalar();
}

void draw_warped(const PlacedBlock& p, int y_lo, int y_hi, const RgbImage& src, const LayerPointers& layer) {
  static const PlanarKernels& kernels = planar_kernels_for_cpu();
  const PlanarRowFn sample = p.bilinear ? kernels.bilinear_row : kernels.nearest_row;
  const PlanarPlacement& q = p.planar;
  const std::int64_t row = y_lo - p.y0, width = p.x1 - p.x0;
  // Each row's first pixel's source position and label, then per pixel
  // along it (spec.md 5.1.5: the incremental forms give the same integers).
  std::int64_t sx = q.sx + row * q.sx_step_y, sy = q.sy + row * q.sy_step_y;
  std::int64_t label = q.label + row * q.label_step_y;
  RowRange in_x(sx, q.sx_step_x, q.sx_step_y, q.src_x0, q.src_x1);
  RowRange in_y(sy, q.sy_step_x, q.sy_step_y, q.src_y0, q.src_y1);
  for (int y = y_lo; y < y_hi; ++y) {
    std::int64_t first = 0, last = width;
    in_x.clip(first, last);
    in_y.clip(first, last);
    if (first < last) {
      const std::size_t i0 = layer.at(p.x0 + first, y);
      const int n = int(last - first);
      sample(layer.rgb + 3 * i0, sx + first * q.sx_step_x, sy + first * q.sy_step_x, q.sx_step_x, q.sy_step_x,
             n, src);
      kernels.labels(layer.label + i0, label + first * q.label_step_x, q.label_step_x, n);
      fill_row(layer.covered + i0, std::uint8_t(1), std::size_t(n));
    }
    in_x.next_row();
    in_y.next_row();
    sx += q.sx_step_y;
    sy += q.sy_step_y;
    label += q.label_step_y;
  }
}

}  // namespace mm::core
