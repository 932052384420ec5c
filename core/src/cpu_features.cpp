#include "mm/core/cpu_features.h"

#include <cstdlib>
#include <cstring>

namespace mm::core {
namespace {

unsigned detect() {
  const char* forced = std::getenv("MMDEC_CPU");
  if (forced && std::strcmp(forced, "scalar") == 0) return 0;
  unsigned flags = 0;
#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  if (__builtin_cpu_supports("sse4.1")) flags |= kCpuSse41;
#endif
  return flags;
}

}  // namespace

unsigned cpu_flags() {
  static const unsigned flags = detect();
  return flags;
}

}  // namespace mm::core
