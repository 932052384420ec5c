#include "mm/core/block_mover.h"

#include <algorithm>

#include "mm/bitstream/fixed_point.h"
#include "mm/core/planar_block.h"
#include "row_ops.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace mm::core {
namespace {

using bs::kOffsetFracBits;
using bs::kOffsetOne;

// Splits a displacement in 1/16 px into a rounded whole part and the rest.
void split(std::int32_t d, std::int64_t& whole, int& rest) {
  whole = (d + kOffsetOne / 2) >> kOffsetFracBits;
  rest = int(d - std::int32_t(whole * kOffsetOne));
}

void draw_nearest(const PlacedBlock& p, int y_lo, int y_hi, const RgbImage& src, const LayerPointers& layer) {
  const std::size_t n = std::size_t(p.x1 - p.x0);
  for (int y = y_lo; y < y_hi; ++y) {
    const std::size_t i = layer.at(p.x0, y);
    copy_row(layer.rgb + 3 * i, src.at(p.x0 - p.dx, y - p.dy), 3 * n);
    fill_row(layer.label + i, p.label, n);
    fill_row(layer.covered + i, std::uint8_t(1), n);
  }
}

// One row of bilinear samples: byte i of the output from byte i of the
// pixel (a), its horizontal neighbour (b) and the two in the neighbouring row
// (c, d). Weights sum to 256 and samples are at most 255, so every sum fits
// in 16 bits, which lets the compiler use 16-bit vector lanes.
void bilinear_bytes_scalar(std::uint8_t* o, const std::uint8_t* a, const std::uint8_t* b,
                           const std::uint8_t* c, const std::uint8_t* d, std::size_t n, std::uint16_t w00,
                           std::uint16_t w10, std::uint16_t w01, std::uint16_t w11) {
  for (std::size_t i = 0; i < n; ++i)
    o[i] = std::uint8_t(std::uint16_t(std::uint16_t(w00 * a[i]) + std::uint16_t(w10 * b[i]) +
                                      std::uint16_t(w01 * c[i]) + std::uint16_t(w11 * d[i]) + 128u) >>
                        8);
}

#if defined(__SSE2__)
// The same eight bytes at a time, in the baseline instruction set of x86-64.
// A row that is not a multiple of 8 ends with a group overlapping the one
// before it: those bytes are computed twice from the same inputs, and
// nothing past the row is read or written.
inline __m128i bilinear8(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
                         const std::uint8_t* d, __m128i w00, __m128i w10, __m128i w01, __m128i w11) {
  const __m128i zero = _mm_setzero_si128();
  auto widen = [&](const std::uint8_t* p) {
    return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)), zero);
  };
  const __m128i sum =
      _mm_add_epi16(_mm_add_epi16(_mm_mullo_epi16(widen(a), w00), _mm_mullo_epi16(widen(b), w10)),
                    _mm_add_epi16(_mm_mullo_epi16(widen(c), w01), _mm_mullo_epi16(widen(d), w11)));
  const __m128i rounded = _mm_srli_epi16(_mm_add_epi16(sum, _mm_set1_epi16(128)), 8);
  return _mm_packus_epi16(rounded, zero);
}
#endif

void bilinear_bytes(std::uint8_t* o, const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
                    const std::uint8_t* d, std::size_t n, std::uint16_t w00, std::uint16_t w10,
                    std::uint16_t w01, std::uint16_t w11) {
#if defined(__SSE2__)
  if (n >= 8) {
    const __m128i v00 = _mm_set1_epi16(std::int16_t(w00)), v10 = _mm_set1_epi16(std::int16_t(w10));
    const __m128i v01 = _mm_set1_epi16(std::int16_t(w01)), v11 = _mm_set1_epi16(std::int16_t(w11));
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8)
      _mm_storel_epi64(reinterpret_cast<__m128i*>(o + i),
                       bilinear8(a + i, b + i, c + i, d + i, v00, v10, v01, v11));
    if (i < n) {
      const std::size_t j = n - 8;
      _mm_storel_epi64(reinterpret_cast<__m128i*>(o + j),
                       bilinear8(a + j, b + j, c + j, d + j, v00, v10, v01, v11));
    }
    return;
  }
#endif
  bilinear_bytes_scalar(o, a, b, c, d, n, w00, w10, w01, w11);
}

void draw_bilinear(const PlacedBlock& p, int y_lo, int y_hi, const RgbImage& src,
                   const LayerPointers& layer) {
  // Destination pixel X samples the source at X - dx - e/16: between pixel
  // X - dx and its neighbour on the side the remainder points away from,
  // clamped to the image (the pixel itself at the edge).
  const int nx = p.ex > 0 ? -1 : 1, ny = p.ey > 0 ? -1 : 1;
  const std::uint32_t fx = std::uint32_t(p.ex < 0 ? -p.ex : p.ex),
                      fy = std::uint32_t(p.ey < 0 ? -p.ey : p.ey);
  const auto w00 = std::uint16_t((16 - fx) * (16 - fy)), w10 = std::uint16_t(fx * (16 - fy)),
             w01 = std::uint16_t((16 - fx) * fy), w11 = std::uint16_t(fx * fy);
  const int n = p.x1 - p.x0;
  const int sx0 = p.x0 - p.dx, sx_last = sx0 + n - 1;
  // Which of the row's pixels have their neighbour clamped onto themselves:
  // at most the first (nx = -1 at column 0) or the last (nx = 1 at the
  // right edge).
  const int first = nx < 0 && sx0 == 0 ? 1 : 0;
  const int last = nx > 0 && sx_last == src.width - 1 ? 1 : 0;
  const std::ptrdiff_t step = 3 * nx;
  for (int y = y_lo; y < y_hi; ++y) {
    const int sy = y - p.dy, sy2 = std::clamp(sy + ny, 0, src.height - 1);
    const std::uint8_t* a = src.at(sx0, sy);
    const std::uint8_t* c = src.at(sx0, sy2);
    const std::size_t i = layer.at(p.x0, y);
    fill_row(layer.label + i, p.label, std::size_t(n));
    fill_row(layer.covered + i, std::uint8_t(1), std::size_t(n));
    std::uint8_t* o = layer.rgb + 3 * i;
    if (first) bilinear_bytes(o, a, a, c, c, 3, w00, w10, w01, w11);
    const std::size_t k = std::size_t(3 * first);
    bilinear_bytes(o + k, a + k, a + k + step, c + k, c + k + step, std::size_t(3 * (n - first - last)), w00,
                   w10, w01, w11);
    if (last) {
      const std::size_t e = std::size_t(3 * (n - 1));
      bilinear_bytes(o + e, a + e, a + e, c + e, c + e, 3, w00, w10, w01, w11);
    }
  }
}

}  // namespace

bool place_block(const bs::Block& b, const RgbImage& src, std::uint8_t motion_model, const SourceParams& sp,
                 Resampling resampling, int width, int height, PlacedBlock& p) {
  if (b.x >= src.width || b.y >= src.height || b.size_log2 > 8) return false;
  if (motion_model == bs::kMotionModelPlanar)
    return place_planar(b, src.width, src.height, sp.projective, resampling == Resampling::bilinear, width,
                        height, p);
  std::int32_t dx = 0, dy = 0;
  if (!block_displacement(b, src.width, src.height, motion_model, sp, dx, dy)) return false;
  std::int64_t wx = 0, wy = 0;
  int ex = 0, ey = 0;
  split(dx, wx, ex);
  split(dy, wy, ey);
  // The destination clipped to the frame, in 64 bits: a stream may carry
  // displacements far outside it.
  const std::int64_t size = std::int64_t(1) << b.size_log2;
  const std::int64_t x0 = std::max<std::int64_t>(b.x + wx, 0), y0 = std::max<std::int64_t>(b.y + wy, 0);
  const std::int64_t x1 = std::min<std::int64_t>(std::min<std::int64_t>(b.x + size, src.width) + wx, width);
  const std::int64_t y1 = std::min<std::int64_t>(std::min<std::int64_t>(b.y + size, src.height) + wy, height);
  if (x0 >= x1 || y0 >= y1) return false;
  p.x0 = std::int32_t(x0);
  p.y0 = std::int32_t(y0);
  p.x1 = std::int32_t(x1);
  p.y1 = std::int32_t(y1);
  p.dx = std::int32_t(wx);
  p.dy = std::int32_t(wy);
  p.ex = std::int8_t(ex);
  p.ey = std::int8_t(ey);
  p.source = b.source;
  p.bilinear = resampling == Resampling::bilinear && (ex != 0 || ey != 0);
  p.label = b.disparity;
  p.warped = false;
  return true;
}

void draw_placed(const PlacedBlock& p, int y_lo, int y_hi, const RgbImage& src, const LayerPointers& layer) {
  if (p.warped)
    draw_warped(p, y_lo, y_hi, src, layer);
  else if (p.bilinear)
    draw_bilinear(p, y_lo, y_hi, src, layer);
  else
    draw_nearest(p, y_lo, y_hi, src, layer);
}

bool block_displacement(const bs::Block& b, int width, int height, std::uint8_t motion_model,
                        const SourceParams& sp, std::int32_t& dx, std::int32_t& dy) {
  // A planar block (model 2) moves its anchor as a model 1 block with the
  // plane's value there would.
  if (bs::uses_projective_params(motion_model)) {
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

void move_blocks(const bs::Face& face, std::span<const RgbImage* const> sources, const FrameParams& params,
                 Resampling resampling, Canvas& canvas, int only_source) {
  LayerPointers layers[kMaxSources];
  for (int s = 0; s < canvas.sources(); ++s) layers[s] = canvas.pointers(s);
  for (const bs::Block& b : face.blocks) {
    if (only_source >= 0 && b.source != only_source) continue;
    if (b.source >= sources.size() || b.source >= canvas.sources()) continue;
    const RgbImage& src = *sources[b.source];
    PlacedBlock p;
    if (!place_block(b, src, face.motion_model, params.sources[b.source], resampling, canvas.width(),
                     canvas.height(), p))
      continue;
    draw_placed(p, p.y0, p.y1, src, layers[b.source]);
  }
}

}  // namespace mm::core
