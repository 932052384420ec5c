// Short-row copies and fills for drawing blocks. Block rows are mostly 2 to
// 32 pixels long, where a call to memcpy/memset costs more than the bytes:
// these cover a row with a few fixed-size moves, the last one overlapping
// the one before it rather than running past the row (the bytes beyond it
// belong to other blocks).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace mm::core {

inline void copy_row(std::uint8_t* dst, const std::uint8_t* src, std::size_t n) {
  if (n >= 16) {
    std::size_t i = 0;
    for (; i + 16 <= n; i += 16) std::memcpy(dst + i, src + i, 16);
    if (i < n) std::memcpy(dst + n - 16, src + n - 16, 16);
  } else if (n >= 8) {
    std::uint64_t a, b;
    std::memcpy(&a, src, 8);
    std::memcpy(&b, src + n - 8, 8);
    std::memcpy(dst, &a, 8);
    std::memcpy(dst + n - 8, &b, 8);
  } else if (n >= 4) {
    std::uint32_t a, b;
    std::memcpy(&a, src, 4);
    std::memcpy(&b, src + n - 4, 4);
    std::memcpy(dst, &a, 4);
    std::memcpy(dst + n - 4, &b, 4);
  } else {
    for (std::size_t i = 0; i < n; ++i) dst[i] = src[i];
  }
}

// Fills `bytes` bytes (a multiple of sizeof(T)) with copies of the 8-byte
// pattern `word`, whose every T-aligned part is the same value.
inline void fill_row_pattern(std::uint8_t* dst, std::uint64_t word, std::size_t bytes) {
  if (bytes >= 8) {
    std::size_t i = 0;
    for (; i + 8 <= bytes; i += 8) std::memcpy(dst + i, &word, 8);
    if (i < bytes) std::memcpy(dst + bytes - 8, &word, 8);
  } else if (bytes >= 4) {
    std::memcpy(dst, &word, 4);
    std::memcpy(dst + bytes - 4, &word, 4);
  } else {
    std::memcpy(dst, &word, bytes);
  }
}

inline void fill_row(std::uint16_t* dst, std::uint16_t value, std::size_t n) {
  if (n < 2) {
    if (n) dst[0] = value;
    return;
  }
  fill_row_pattern(reinterpret_cast<std::uint8_t*>(dst), 0x0001000100010001ull * value, 2 * n);
}

inline void fill_row(std::uint8_t* dst, std::uint8_t value, std::size_t n) {
  fill_row_pattern(dst, 0x0101010101010101ull * value, n);
}

}  // namespace mm::core
