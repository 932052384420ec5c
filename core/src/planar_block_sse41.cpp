// The row kernels of draw_warped (planar_block.h) four pixels at a time with
// SSE4.1, and the bilinear one eight at a time with AVX2, compiled for those
// extensions by function attribute so the rest of the library keeps the
// baseline instruction set. They give exactly the bytes
// of the portable kernels in planar_block.cpp (tests/simd_kernels_test.cpp).
//
// A run is drawn in groups of four pixels, the last group overlapping the one
// before it (those pixels are written twice with the same bytes); a run
// shorter than four repeats its last position in the spare lanes and stores
// only its own pixels. Nothing outside the run's 3 n bytes is written.
#include "mm/core/planar_block.h"

#ifdef MM_HAVE_PLANAR_SSE41

#include <immintrin.h>

#include <algorithm>
#include <cstring>

#include "row_ops.h"

namespace mm::core {
namespace {

#define MM_SSE41 __attribute__((target("sse4.1")))

// Lanes k..k+3 of a run's positions v + j d (2^-20 px), minus `bias`, as
// two vectors of two 64-bit lanes; lanes past the run's end (j >= n) repeat
// its last position.
struct Positions {
  __m128i lo, hi;
};

MM_SSE41 inline Positions positions(std::int64_t v, std::int64_t d, int k, int n, std::int64_t bias) {
  std::int64_t p[4];
  for (int j = 0; j < 4; ++j) p[j] = v + std::int64_t(std::min(k + j, n - 1)) * d - bias;
  return {_mm_set_epi64x(p[1], p[0]), _mm_set_epi64x(p[3], p[2])};
}

// The low 32 bits of (lanes >> shift) of both halves, as four 32-bit lanes
// (the positions are non-negative, so the logical shift is the arithmetic
// one).
MM_SSE41 inline __m128i shifted32(const Positions& p, int shift) {
  const __m128i lo = _mm_srli_epi64(p.lo, shift), hi = _mm_srli_epi64(p.hi, shift);
  return _mm_castps_si128(
      _mm_shuffle_ps(_mm_castsi128_ps(lo), _mm_castsi128_ps(hi), _MM_SHUFFLE(2, 0, 2, 0)));
}

MM_SSE41 inline void add(Positions& p, __m128i step) {
  p.lo = _mm_add_epi64(p.lo, step);
  p.hi = _mm_add_epi64(p.hi, step);
}

// Four pixels' 12 bytes (low end of the vector) to o: 16 bytes where the run
// has at least two more pixels after them, else exactly 12.
MM_SSE41 inline void store12(std::uint8_t* o, __m128i v, bool room) {
  if (room) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(o), v);
  } else {
    _mm_storel_epi64(reinterpret_cast<__m128i*>(o), v);
    const std::int32_t last = _mm_extract_epi32(v, 2);
    std::memcpy(o + 8, &last, 4);
  }
}

// The first n < 4 pixels of a group.
MM_SSE41 inline void store_partial(std::uint8_t* o, __m128i v, int n) {
  std::uint8_t bytes[16];
  _mm_storeu_si128(reinterpret_cast<__m128i*>(bytes), v);
  std::memcpy(o, bytes, std::size_t(3 * n));
}

// Pixels 0-3 of 16 bytes [rgb_ rgb_ rgb_ rgb_] packed to the low 12.
MM_SSE41 inline __m128i compact12(__m128i v) {
  return _mm_shuffle_epi8(v, _mm_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1));
}

MM_SSE41 inline std::int32_t load32(const std::uint8_t* p) {
  std::int32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// Nearest: the pixels containing four positions, each read as 4 bytes (the
// caller makes sure none is the image's last pixel).
MM_SSE41 inline __m128i nearest4(const std::uint8_t* base, std::int32_t stride, const Positions& x,
                                 const Positions& y) {
  const __m128i ix = shifted32(x, kSourcePositionBits), iy = shifted32(y, kSourcePositionBits);
  const __m128i off =
      _mm_add_epi32(_mm_mullo_epi32(iy, _mm_set1_epi32(stride)), _mm_add_epi32(ix, _mm_add_epi32(ix, ix)));
  alignas(16) std::int32_t o[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(o), off);
  __m128i v = _mm_cvtsi32_si128(load32(base + o[0]));
  v = _mm_insert_epi32(v, load32(base + o[1]), 1);
  v = _mm_insert_epi32(v, load32(base + o[2]), 2);
  v = _mm_insert_epi32(v, load32(base + o[3]), 3);
  return compact12(v);
}

MM_SSE41 void nearest_row_sse41(std::uint8_t* o, std::int64_t sx, std::int64_t sy, std::int64_t dx,
                                std::int64_t dy, int n, const RgbImage& src) {
  if (n <= 0) return;
  // A 4-byte read of the image's last pixel would pass its end; the run's
  // ends bound its pixels, so one test tells whether it can meet it.
  const std::int64_t last_x = sx + std::int64_t(n - 1) * dx, last_y = sy + std::int64_t(n - 1) * dy;
  const std::int64_t max_ix = std::max(sx, last_x) >> kSourcePositionBits;
  const std::int64_t max_iy = std::max(sy, last_y) >> kSourcePositionBits;
  if (max_ix >= src.width - 1 && max_iy >= src.height - 1) {
    planar_nearest_row_scalar(o, sx, sy, dx, dy, n, src);
    return;
  }
  const std::uint8_t* base = src.pixels.data();
  const std::int32_t stride = 3 * src.width;
  if (n < 4) {
    store_partial(o, nearest4(base, stride, positions(sx, dx, 0, n, 0), positions(sy, dy, 0, n, 0)), n);
    return;
  }
  Positions x = positions(sx, dx, 0, n, 0), y = positions(sy, dy, 0, n, 0);
  const __m128i step_x = _mm_set1_epi64x(4 * dx), step_y = _mm_set1_epi64x(4 * dy);
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    store12(o + 3 * k, nearest4(base, stride, x, y), k + 6 <= n);
    add(x, step_x);
    add(y, step_y);
  }
  if (k < n) {
    k = n - 4;
    store12(o + 3 * k, nearest4(base, stride, positions(sx, dx, k, n, 0), positions(sy, dy, k, n, 0)), false);
  }
}

// Bilinear, for a run whose samples are all interior (planar_row_interior):
// per pixel, 8 bytes from its upper-left neighbour's row (that pixel A and
// its right neighbour B) and 8 from the row below (C, D), shuffled into the
// byte pairs (A, B) and (C, D) of each channel. First across, (16 - Fx) *
// left + Fx * right (at most 16 * 255), then down, (16 - Fy) * upper + Fy *
// lower (at most 256 * 255), which is W00 A + W10 B + W01 C + W11 D
// exactly; + 128 >> 8 still fits 16 bits.
template <int J>
MM_SSE41 inline __m128i lane(__m128i v) {
  return _mm_shuffle_epi32(v, J * 0x55);
}

MM_SSE41 inline __m128i load8(const std::uint8_t* p) {
  return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
}

// One pixel to its three channels, unrounded, in 32-bit lanes 0-2 (lane 3
// zero): wx holds the byte pair (16 - Fx, Fx), wy the 16-bit pair (16 - Fy,
// Fy), each repeated.
MM_SSE41 inline __m128i bilinear1(const std::uint8_t* a, std::int32_t stride, __m128i wx, __m128i wy) {
  // Bytes 0-7 the upper row's (A then B), 8-15 the lower's (C then D), to
  // (A0, B0), (C0, D0), (A1, B1), (C1, D1), (A2, B2), (C2, D2), zeros.
  const __m128i order = _mm_setr_epi8(0, 3, 8, 11, 1, 4, 9, 12, 2, 5, 10, 13, -1, -1, -1, -1);
  const __m128i rows = _mm_unpacklo_epi64(load8(a), load8(a + stride));
  const __m128i across = _mm_maddubs_epi16(_mm_shuffle_epi8(rows, order), wx);
  return _mm_madd_epi16(across, wy);
}

MM_SSE41 inline __m128i bilinear4(const std::uint8_t* base, std::int32_t stride, const Positions& x,
                                  const Positions& y) {
  const __m128i tx = shifted32(x, 16), ty = shifted32(y, 16);  // in 1/16 px, >= 0
  const __m128i fifteen = _mm_set1_epi32(15), sixteen = _mm_set1_epi32(16);
  const __m128i fx = _mm_and_si128(tx, fifteen), fy = _mm_and_si128(ty, fifteen);
  const __m128i ix = _mm_srli_epi32(tx, 4), iy = _mm_srli_epi32(ty, 4);
  const __m128i off =
      _mm_add_epi32(_mm_mullo_epi32(iy, _mm_set1_epi32(stride)), _mm_add_epi32(ix, _mm_add_epi32(ix, ix)));
  // Per pixel (32-bit lane): the byte pair (16 - Fx, Fx) in both 16-bit
  // halves, and the 16-bit pair (16 - Fy, Fy).
  const __m128i wx16 = _mm_or_si128(_mm_sub_epi32(sixteen, fx), _mm_slli_epi32(fx, 8));
  const __m128i wx = _mm_or_si128(wx16, _mm_slli_epi32(wx16, 16));
  const __m128i wy = _mm_or_si128(_mm_sub_epi32(sixteen, fy), _mm_slli_epi32(fy, 16));
  alignas(16) std::int32_t o[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(o), off);
  const __m128i v01 = _mm_packus_epi32(bilinear1(base + o[0], stride, lane<0>(wx), lane<0>(wy)),
                                       bilinear1(base + o[1], stride, lane<1>(wx), lane<1>(wy)));
  const __m128i v23 = _mm_packus_epi32(bilinear1(base + o[2], stride, lane<2>(wx), lane<2>(wy)),
                                       bilinear1(base + o[3], stride, lane<3>(wx), lane<3>(wy)));
  const __m128i round = _mm_set1_epi16(128);
  return compact12(_mm_packus_epi16(_mm_srli_epi16(_mm_add_epi16(v01, round), 8),
                                    _mm_srli_epi16(_mm_add_epi16(v23, round), 8)));
}

MM_SSE41 void bilinear_row_sse41(std::uint8_t* o, std::int64_t sx, std::int64_t sy, std::int64_t dx,
                                 std::int64_t dy, int n, const RgbImage& src) {
  if (n <= 0) return;
  if (!planar_row_interior(sx, sy, dx, dy, n, src)) {
    planar_bilinear_row_scalar(o, sx, sy, dx, dy, n, src);
    return;
  }
  const std::uint8_t* base = src.pixels.data();
  const std::int32_t stride = 3 * src.width;
  constexpr std::int64_t half = std::int64_t(1) << 19;  // half a pixel, 2^-20 px
  if (n < 4) {
    store_partial(o, bilinear4(base, stride, positions(sx, dx, 0, n, half), positions(sy, dy, 0, n, half)),
                  n);
    return;
  }
  Positions x = positions(sx, dx, 0, n, half), y = positions(sy, dy, 0, n, half);
  const __m128i step_x = _mm_set1_epi64x(4 * dx), step_y = _mm_set1_epi64x(4 * dy);
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    store12(o + 3 * k, bilinear4(base, stride, x, y), k + 6 <= n);
    add(x, step_x);
    add(y, step_y);
  }
  if (k < n) {
    k = n - 4;
    store12(o + 3 * k, bilinear4(base, stride, positions(sx, dx, k, n, half), positions(sy, dy, k, n, half)),
            false);
  }
}

// Labels: where the run's two ends are inside [0, 65535] every label between
// is (they are linear in k), so there is nothing to clamp and, the labels
// being non-negative, the logical shift is the arithmetic one.
MM_SSE41 inline __m128i labels8(__m128i l01, __m128i l23, __m128i l45, __m128i l67) {
  const auto low32 = [](__m128i a, __m128i b) {
    return _mm_castps_si128(_mm_shuffle_ps(_mm_castsi128_ps(_mm_srli_epi64(a, 24)),
                                           _mm_castsi128_ps(_mm_srli_epi64(b, 24)), _MM_SHUFFLE(2, 0, 2, 0)));
  };
  return _mm_packus_epi32(low32(l01, l23), low32(l45, l67));
}

MM_SSE41 void labels_sse41(std::uint16_t* out, std::int64_t label, std::int64_t step, int n) {
  if (n <= 0) return;
  const std::int64_t first = label >> 24, last = (label + std::int64_t(n - 1) * step) >> 24;
  const std::int64_t lo = std::min(first, last), hi = std::max(first, last);
  if (hi < 0 || lo > 65535) {  // all clamped to one end
    fill_row(out, std::uint16_t(hi < 0 ? 0 : 65535), std::size_t(n));
    return;
  }
  if (lo < 0 || hi > 65535 || n < 8) {
    planar_labels_scalar(out, label, step, n);
    return;
  }
  const auto at = [&](int k, __m128i& l01, __m128i& l23, __m128i& l45, __m128i& l67) {
    const std::int64_t l = label + std::int64_t(k) * step;
    l01 = _mm_set_epi64x(l + step, l);
    const __m128i two = _mm_set1_epi64x(2 * step);
    l23 = _mm_add_epi64(l01, two);
    l45 = _mm_add_epi64(l23, two);
    l67 = _mm_add_epi64(l45, two);
  };
  __m128i l01, l23, l45, l67;
  at(0, l01, l23, l45, l67);
  const __m128i eight = _mm_set1_epi64x(8 * step);
  int k = 0;
  for (; k + 8 <= n; k += 8) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + k), labels8(l01, l23, l45, l67));
    l01 = _mm_add_epi64(l01, eight);
    l23 = _mm_add_epi64(l23, eight);
    l45 = _mm_add_epi64(l45, eight);
    l67 = _mm_add_epi64(l67, eight);
  }
  if (k < n) {  // the last eight, overlapping
    at(n - 8, l01, l23, l45, l67);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + n - 8), labels8(l01, l23, l45, l67));
  }
}

// The bilinear kernel eight pixels at a time with AVX2: the same arithmetic
// as bilinear4, a pixel per 128-bit half (pixels j and j + 4 together), and
// the positions stepped in 32-bit lanes: S - 2^19 = H 2^16 + L with 0 <= L <
// 2^16, so H is the position in 1/16 px, and adding D = DH 2^16 + DL adds DH
// to H and DL to L, carrying L >> 16 into H.
#define MM_AVX2 __attribute__((target("avx2")))

struct Split {
  __m256i hi, lo;
};

MM_AVX2 inline Split split8(std::int64_t v, std::int64_t d, int k, int n) {
  alignas(32) std::int32_t hi[8], lo[8];
  for (int j = 0; j < 8; ++j) {
    const std::int64_t s = v + std::int64_t(std::min(k + j, n - 1)) * d - (std::int64_t(1) << 19);
    hi[j] = std::int32_t(s >> 16);
    lo[j] = std::int32_t(s & 0xFFFF);
  }
  return {_mm256_load_si256(reinterpret_cast<const __m256i*>(hi)),
          _mm256_load_si256(reinterpret_cast<const __m256i*>(lo))};
}

MM_AVX2 inline void step8(Split& s, __m256i dhi, __m256i dlo) {
  const __m256i lo = _mm256_add_epi32(s.lo, dlo);
  s.hi = _mm256_add_epi32(_mm256_add_epi32(s.hi, dhi), _mm256_srli_epi32(lo, 16));
  s.lo = _mm256_and_si256(lo, _mm256_set1_epi32(0xFFFF));
}

MM_AVX2 inline __m256i rows2(const std::uint8_t* a, const std::uint8_t* b, std::int32_t stride) {
  const __m128i ra = _mm_unpacklo_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(a)),
                                        _mm_loadl_epi64(reinterpret_cast<const __m128i*>(a + stride)));
  const __m128i rb = _mm_unpacklo_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(b)),
                                        _mm_loadl_epi64(reinterpret_cast<const __m128i*>(b + stride)));
  return _mm256_inserti128_si256(_mm256_castsi128_si256(ra), rb, 1);
}

template <int J>
MM_AVX2 inline __m256i pair_of(const std::uint8_t* base, const std::int32_t* o, std::int32_t stride,
                               __m256i wx, __m256i wy) {
  const __m256i order = _mm256_setr_epi8(0, 3, 8, 11, 1, 4, 9, 12, 2, 5, 10, 13, -1, -1, -1, -1, 0, 3, 8, 11,
                                         1, 4, 9, 12, 2, 5, 10, 13, -1, -1, -1, -1);
  const __m256i rows = rows2(base + o[J], base + o[J + 4], stride);
  const __m256i across =
      _mm256_maddubs_epi16(_mm256_shuffle_epi8(rows, order), _mm256_shuffle_epi32(wx, J * 0x55));
  return _mm256_madd_epi16(across, _mm256_shuffle_epi32(wy, J * 0x55));
}

// Eight pixels' 24 bytes: pixels 0-3 in the low 12 bytes of lane 0, 4-7 in
// those of lane 1.
MM_AVX2 inline __m256i bilinear8(const std::uint8_t* base, std::int32_t stride, const Split& x,
                                 const Split& y) {
  const __m256i fifteen = _mm256_set1_epi32(15), sixteen = _mm256_set1_epi32(16);
  const __m256i fx = _mm256_and_si256(x.hi, fifteen), fy = _mm256_and_si256(y.hi, fifteen);
  const __m256i ix = _mm256_srli_epi32(x.hi, 4), iy = _mm256_srli_epi32(y.hi, 4);
  const __m256i off = _mm256_add_epi32(_mm256_mullo_epi32(iy, _mm256_set1_epi32(stride)),
                                       _mm256_add_epi32(ix, _mm256_add_epi32(ix, ix)));
  const __m256i wx16 = _mm256_or_si256(_mm256_sub_epi32(sixteen, fx), _mm256_slli_epi32(fx, 8));
  const __m256i wx = _mm256_or_si256(wx16, _mm256_slli_epi32(wx16, 16));
  const __m256i wy = _mm256_or_si256(_mm256_sub_epi32(sixteen, fy), _mm256_slli_epi32(fy, 16));
  alignas(32) std::int32_t o[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(o), off);
  const __m256i v0 = pair_of<0>(base, o, stride, wx, wy), v1 = pair_of<1>(base, o, stride, wx, wy);
  const __m256i v2 = pair_of<2>(base, o, stride, wx, wy), v3 = pair_of<3>(base, o, stride, wx, wy);
  const __m256i round = _mm256_set1_epi16(128);
  const __m256i v01 = _mm256_srli_epi16(_mm256_add_epi16(_mm256_packus_epi32(v0, v1), round), 8);
  const __m256i v23 = _mm256_srli_epi16(_mm256_add_epi16(_mm256_packus_epi32(v2, v3), round), 8);
  const __m256i compact = _mm256_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1, 0, 1, 2, 4,
                                           5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
  return _mm256_shuffle_epi8(_mm256_packus_epi16(v01, v23), compact);
}

// Eight pixels to o: exactly 24 bytes, or 28 where the run has room.
MM_AVX2 inline void store24(std::uint8_t* o, __m256i v, bool room) {
  const __m128i lo = _mm256_castsi256_si128(v), hi = _mm256_extracti128_si256(v, 1);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(o), lo);  // its last 4 bytes are rewritten next
  if (room) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(o + 12), hi);
  } else {
    _mm_storel_epi64(reinterpret_cast<__m128i*>(o + 12), hi);
    const std::int32_t last = _mm_extract_epi32(hi, 2);
    std::memcpy(o + 20, &last, 4);
  }
}

MM_AVX2 void bilinear_row_avx2(std::uint8_t* o, std::int64_t sx, std::int64_t sy, std::int64_t dx,
                               std::int64_t dy, int n, const RgbImage& src) {
  if (n < 8) {
    bilinear_row_sse41(o, sx, sy, dx, dy, n, src);
    return;
  }
  if (!planar_row_interior(sx, sy, dx, dy, n, src)) {
    planar_bilinear_row_scalar(o, sx, sy, dx, dy, n, src);
    return;
  }
  const std::uint8_t* base = src.pixels.data();
  const std::int32_t stride = 3 * src.width;
  Split x = split8(sx, dx, 0, n), y = split8(sy, dy, 0, n);
  const std::int64_t ex = 8 * dx, ey = 8 * dy;  // |8 D| < 2^28: DH fits 32 bits
  const __m256i dxh = _mm256_set1_epi32(std::int32_t(ex >> 16)),
                dxl = _mm256_set1_epi32(std::int32_t(ex & 0xFFFF));
  const __m256i dyh = _mm256_set1_epi32(std::int32_t(ey >> 16)),
                dyl = _mm256_set1_epi32(std::int32_t(ey & 0xFFFF));
  int k = 0;
  for (; k + 8 <= n; k += 8) {
    store24(o + 3 * k, bilinear8(base, stride, x, y), k + 10 <= n);
    step8(x, dxh, dxl);
    step8(y, dyh, dyl);
  }
  if (k < n) {
    k = n - 8;
    store24(o + 3 * k, bilinear8(base, stride, split8(sx, dx, k, n), split8(sy, dy, k, n)), false);
  }
}
}  // namespace

const PlanarKernels& planar_kernels_sse41() {
  static const PlanarKernels k{nearest_row_sse41, bilinear_row_sse41, labels_sse41};
  return k;
}

const PlanarKernels& planar_kernels_avx2() {
  static const PlanarKernels k{nearest_row_sse41, bilinear_row_avx2, labels_sse41};
  return k;
}

bool planar_cpu_has_avx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}

}  // namespace mm::core

#endif
