// Force-included into every C++ file of the wasm build (scripts/build-wasm):
// what Debian 12's emscripten (3.1.6, libc++ 13) lacks of the C++20 library
// the decoder uses. Each shim exactly as the standard defines it.
#pragma once
#ifdef __cplusplus
#include <bit>
#include <type_traits>
#if !defined(__cpp_lib_bit_cast)
namespace std {
template <class To, class From>
requires(sizeof(To) == sizeof(From) && is_trivially_copyable_v<To> &&
         is_trivially_copyable_v<From>) constexpr To bit_cast(const From& from) noexcept {
  return __builtin_bit_cast(To, from);
}
}  // namespace std
#endif
#endif
