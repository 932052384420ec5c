// Which instruction-set extensions the decoder's kernels may use, found at run
// time so one binary runs everywhere and uses what the machine has. Every
// kernel has a portable version giving the same bytes (tests compare them).
// MMDEC_CPU=scalar in the environment turns the extensions off, for tests and
// for bisecting a mismatch.
#pragma once

namespace mm::core {

enum CpuFlag : unsigned {
  kCpuSse41 = 1u << 0,
};

// The usable flags; computed once.
unsigned cpu_flags();

}  // namespace mm::core
