#include "mm/core/merge_two.h"

#include "mm/core/cpu_features.h"

namespace mm::core {

// The rule of the general merge (Canvas::resolve_rows) for two sources,
// written without branches so the compiler can keep it in registers.
std::size_t merge_two_scalar(const LayerView& a, const LayerView& b, std::uint32_t wa, std::uint32_t wb,
                             std::size_t n, std::uint8_t* __restrict dst, std::uint8_t* __restrict coverage,
                             std::uint16_t* __restrict labels) {
  std::size_t uncovered = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t ca = a.covered[i], cb = b.covered[i];
    const std::uint32_t la = a.label[i], lb = b.label[i];
    const std::uint32_t hi = la > lb ? la : lb, lo = la > lb ? lb : la;
    const bool blend = (ca & cb) && hi - lo <= (hi >> 4) + 16;
    const bool take_b = cb && (!ca || lb > la);
    const std::uint8_t* pa = a.rgb + i * 3;
    const std::uint8_t* pb = b.rgb + i * 3;
    const std::uint8_t* pick = take_b ? pb : pa;
    const std::uint32_t keep = (ca | cb) ? 0xFF : 0;
    std::uint8_t* px = dst + i * 3;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t mixed = (wa * pa[c] + wb * pb[c] + 128) >> 8;
      px[c] = std::uint8_t((blend ? mixed : pick[c]) & keep);
    }
    coverage[i] = std::uint8_t(ca | cb);
    labels[i] = std::uint16_t(keep ? (take_b ? lb : la) : 0);
    uncovered += 1 - (ca | cb);
  }
  return uncovered;
}

MergeTwoFn merge_two_for_cpu() {
#ifdef MM_HAVE_SSE41_KERNELS
  if (cpu_flags() & kCpuSse41) return merge_two_sse41;
#endif
  return merge_two_scalar;
}

}  // namespace mm::core
