// merge_two_scalar() sixteen pixels at a time with SSE4.1, compiled for that
// extension by function attribute so the rest of the library keeps the
// baseline instruction set. Per-pixel decisions are made on the labels and
// coverage as 16-lane byte masks, then spread to the 48 colour bytes.
#include "mm/core/merge_two.h"

#ifdef MM_HAVE_SSE41_KERNELS

#include <smmintrin.h>

namespace mm::core {
namespace {

#define MM_SSE41 __attribute__((target("sse4.1")))

// Per 16-bit lane: a and b are one surface (canvas.h same_surface()).
MM_SSE41 inline __m128i same_surface16(__m128i a, __m128i b) {
  const __m128i hi = _mm_max_epu16(a, b), lo = _mm_min_epu16(a, b);
  const __m128i difference = _mm_sub_epi16(hi, lo);
  const __m128i margin = _mm_add_epi16(_mm_srli_epi16(hi, 4), _mm_set1_epi16(16));
  return _mm_cmpeq_epi16(_mm_max_epu16(difference, margin), margin);
}

// Per 16-bit lane: b > a, unsigned.
MM_SSE41 inline __m128i greater16(__m128i b, __m128i a) {
  return _mm_xor_si128(_mm_cmpeq_epi16(_mm_max_epu16(a, b), a), _mm_set1_epi32(-1));
}

// (wa * a + wb * b + 128) >> 8 per byte; the sum fits 16 bits as wa + wb = 256.
MM_SSE41 inline __m128i mix(__m128i a, __m128i b, __m128i wa, __m128i wb) {
  const __m128i zero = _mm_setzero_si128(), round = _mm_set1_epi16(128);
  const __m128i lo = _mm_add_epi16(_mm_add_epi16(_mm_mullo_epi16(_mm_unpacklo_epi8(a, zero), wa),
                                                 _mm_mullo_epi16(_mm_unpacklo_epi8(b, zero), wb)),
                                   round);
  const __m128i hi = _mm_add_epi16(_mm_add_epi16(_mm_mullo_epi16(_mm_unpackhi_epi8(a, zero), wa),
                                                 _mm_mullo_epi16(_mm_unpackhi_epi8(b, zero), wb)),
                                   round);
  return _mm_packus_epi16(_mm_srli_epi16(lo, 8), _mm_srli_epi16(hi, 8));
}

}  // namespace

MM_SSE41 std::size_t merge_two_sse41(const LayerView& a, const LayerView& b, std::uint32_t wa,
                                     std::uint32_t wb, std::size_t n, std::uint8_t* dst,
                                     std::uint8_t* coverage, std::uint16_t* labels) {
  const __m128i zero = _mm_setzero_si128(), ones = _mm_set1_epi32(-1);
  const __m128i vwa = _mm_set1_epi16(std::int16_t(wa)), vwb = _mm_set1_epi16(std::int16_t(wb));
  // Byte k of pixel p of 16 lies in colour vector (3p + k) / 16.
  const __m128i spread[3] = {_mm_setr_epi8(0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 5),
                             _mm_setr_epi8(5, 5, 6, 6, 6, 7, 7, 7, 8, 8, 8, 9, 9, 9, 10, 10),
                             _mm_setr_epi8(10, 11, 11, 11, 12, 12, 12, 13, 13, 13, 14, 14, 14, 15, 15, 15)};
  std::size_t uncovered = 0, i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m128i ca = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a.covered + i));
    const __m128i cb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b.covered + i));
    const __m128i none_a = _mm_cmpeq_epi8(ca, zero), none_b = _mm_cmpeq_epi8(cb, zero);
    const __m128i la0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a.label + i));
    const __m128i la1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a.label + i + 8));
    const __m128i lb0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b.label + i));
    const __m128i lb1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b.label + i + 8));
    const __m128i same = _mm_packs_epi16(same_surface16(la0, lb0), same_surface16(la1, lb1));
    const __m128i b_nearer = _mm_packs_epi16(greater16(lb0, la0), greater16(lb1, la1));
    const __m128i neither = _mm_and_si128(none_a, none_b);
    const __m128i blend = _mm_andnot_si128(_mm_or_si128(none_a, none_b), same);
    const __m128i take_b = _mm_andnot_si128(none_b, _mm_or_si128(none_a, b_nearer));
    const __m128i keep = _mm_xor_si128(neither, ones);

    _mm_storeu_si128(reinterpret_cast<__m128i*>(coverage + i), _mm_or_si128(ca, cb));
    uncovered += std::size_t(__builtin_popcount(unsigned(_mm_movemask_epi8(neither))));
    const __m128i take_b0 = _mm_unpacklo_epi8(take_b, take_b), take_b1 = _mm_unpackhi_epi8(take_b, take_b);
    const __m128i keep0 = _mm_unpacklo_epi8(keep, keep), keep1 = _mm_unpackhi_epi8(keep, keep);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(labels + i),
                     _mm_and_si128(_mm_blendv_epi8(la0, lb0, take_b0), keep0));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(labels + i + 8),
                     _mm_and_si128(_mm_blendv_epi8(la1, lb1, take_b1), keep1));

    for (int k = 0; k < 3; ++k) {
      const std::size_t at = 3 * i + 16 * std::size_t(k);
      const __m128i pa = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a.rgb + at));
      const __m128i pb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b.rgb + at));
      const __m128i pick = _mm_blendv_epi8(pa, pb, _mm_shuffle_epi8(take_b, spread[k]));
      const __m128i out = _mm_blendv_epi8(pick, mix(pa, pb, vwa, vwb), _mm_shuffle_epi8(blend, spread[k]));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + at),
                       _mm_and_si128(out, _mm_shuffle_epi8(keep, spread[k])));
    }
  }
  const LayerView rest_a{a.rgb + 3 * i, a.label + i, a.covered + i};
  const LayerView rest_b{b.rgb + 3 * i, b.label + i, b.covered + i};
  return uncovered + merge_two_scalar(rest_a, rest_b, wa, wb, n - i, dst + 3 * i, coverage + i, labels + i);
}

}  // namespace mm::core

#endif
