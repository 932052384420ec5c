// The merge of an arc's two layers (spec.md 5.3.4 with two sources whose
// weights sum to 256): the hot loop of the compositing, in a portable version
// and vector versions that must give exactly its bytes.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mm::core {

// Raw views of a layer: byte stores alias everything, so going through the
// vectors would make the compiler reload every pointer after each store.
struct LayerView {
  const std::uint8_t* rgb;
  const std::uint16_t* label;
  const std::uint8_t* covered;  // 0 or 1
};

// Merges `n` pixels into `dst` (RGB), `coverage` and `labels`; returns how
// many pixels neither layer covers.
using MergeTwoFn = std::size_t (*)(const LayerView& a, const LayerView& b, std::uint32_t wa, std::uint32_t wb,
                                   std::size_t n, std::uint8_t* dst, std::uint8_t* coverage,
                                   std::uint16_t* labels);

std::size_t merge_two_scalar(const LayerView& a, const LayerView& b, std::uint32_t wa, std::uint32_t wb,
                             std::size_t n, std::uint8_t* dst, std::uint8_t* coverage, std::uint16_t* labels);

#if defined(__x86_64__) || defined(__i386__)
#define MM_HAVE_SSE41_KERNELS 1
std::size_t merge_two_sse41(const LayerView& a, const LayerView& b, std::uint32_t wa, std::uint32_t wb,
                            std::size_t n, std::uint8_t* dst, std::uint8_t* coverage, std::uint16_t* labels);
#endif

// The fastest version this machine runs (cpu_features.h).
MergeTwoFn merge_two_for_cpu();

}  // namespace mm::core
