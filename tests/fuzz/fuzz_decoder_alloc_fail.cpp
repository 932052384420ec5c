// libFuzzer target: the decoder while allocations fail. This program replaces
// the global operator new / delete (every overload: plain, array, nothrow,
// aligned, sized) with ones that fail - throwing std::bad_alloc, or returning
// nullptr for the nothrow forms - whenever a countdown seeded from the input
// runs out. The library must then return an error code (mmdec.h), never
// crash, leak (LeakSanitizer is on) or let an exception out.
//
// Only C++ allocations fail: dav1d and zstd allocate with malloc and are
// out of scope here (they have their own failure handling and fuzzers).
//
// Input: a stream that starts with the signature is used whole, the
// countdown seeded from its last chunk's CRC field (which the harness
// repairs, so the fuzzer may set it freely); any other input is a 4-byte
// seed followed by the stream.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>

#include "fuzz_decode.h"

namespace {

// Armed only on the thread running the input, so neither libFuzzer's own
// threads nor the harness's bookkeeping ever see a failure.
thread_local bool t_armed = false;
thread_local std::uint32_t t_countdown = 0;
thread_local std::uint64_t t_state = 0;

void arm(std::uint32_t seed) {
  t_state = seed;
  // The first failure: the n-th allocation, n spread over every scale from
  // 0 to 65535 (the low 16 bits shifted right by the next 4).
  t_countdown = (seed & 0xFFFF) >> ((seed >> 16) & 15);
  t_armed = true;
}

bool should_fail() {
  if (!t_armed) return false;
  if (t_countdown > 0) {
    --t_countdown;
    return false;
  }
  // Later failures follow 0..63 allocations apart: a library that recovers
  // from one failure meets more.
  t_state = t_state * 6364136223846793005ull + 1442695040888963407ull;
  t_countdown = std::uint32_t(t_state >> 58);
  return true;
}

void* allocate(std::size_t n, std::size_t align) noexcept {
  if (should_fail()) return nullptr;
  if (n == 0) n = 1;
  if (align <= alignof(std::max_align_t)) return std::malloc(n);
  void* p = nullptr;
  return posix_memalign(&p, align, n) == 0 ? p : nullptr;
}

void* allocate_or_throw(std::size_t n, std::size_t align) {
  void* p = allocate(n, align);
  if (!p) throw std::bad_alloc();
  return p;
}

constexpr std::size_t kPlain = alignof(std::max_align_t);

// libFuzzer allocates when it saves a crashing input, on the crashing
// thread: stop failing allocations on every way to a crash - our checks,
// an exception escaping (std::terminate) and sanitizer reports (the summary
// hook below runs before the sanitizer dies).
void disarm() {
  t_armed = false;
}
std::terminate_handler g_previous_terminate = nullptr;
[[noreturn]] void on_terminate() {
  disarm();
  if (g_previous_terminate) g_previous_terminate();
  std::abort();
}
[[maybe_unused]] const bool g_installed = [] {
  mm::fuzz::before_abort = disarm;
  g_previous_terminate = std::set_terminate(on_terminate);
  return true;
}();

}  // namespace

extern "C" void __sanitizer_report_error_summary(const char* summary) {
  disarm();
  std::fprintf(stderr, "%s\n", summary);
}

void* operator new(std::size_t n) {
  return allocate_or_throw(n, kPlain);
}
void* operator new[](std::size_t n) {
  return allocate_or_throw(n, kPlain);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return allocate(n, kPlain);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return allocate(n, kPlain);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return allocate_or_throw(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return allocate_or_throw(n, std::size_t(a));
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate(n, std::size_t(a));
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::uint32_t seed = 0;
  if (mm::fuzz::has_signature(data, size)) {
    if (size >= 4) seed = mm::fuzz::le32(data + size - 4);
  } else {
    if (size < 4) return 0;
    seed = mm::fuzz::le32(data);
    data += 4;
    size -= 4;
  }
  // The same stream without failures, to compare with.
  const mm::fuzz::Outcome clean = mm::fuzz::decode_all(data, size, 1);
  arm(seed);
  const mm::fuzz::Outcome failing = mm::fuzz::decode_all(data, size, 1);
  t_armed = false;
  // A failed allocation may fail a call (ENOMEM), but never make a bad
  // stream decode, a good one look damaged, or a decoded frame differ.
  if (failing.open_rc == 0 && clean.open_rc != 0)
    mm::fuzz::fail("a stream opened only while allocations failed");
  if (failing.open_rc == MMDEC_ERR(EBADMSG) && clean.open_rc == 0)
    mm::fuzz::fail("an allocation failure in mmdec_open was reported as a damaged stream");
  if (failing.open_rc != 0 || clean.open_rc != 0) return 0;
  for (int i = 0; i < clean.count; ++i) {
    if (failing.rc[i] == 0 && (clean.rc[i] != 0 || failing.hash[i] != clean.hash[i]))
      mm::fuzz::fail("a frame decoded differently while allocations failed");
    if (failing.rc[i] == MMDEC_ERR(EBADMSG) && clean.rc[i] == 0)
      mm::fuzz::fail("an allocation failure was reported as a damaged stream");
  }
  return 0;
}
