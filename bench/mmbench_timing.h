// Wall-clock medians. The machine is shared, so every figure is the median
// of several runs: a neighbour's burst lands in a few runs, not in the
// median. Beside the wall time, the CPU time of the same runs (this
// process's threads, or the children it waited for), which time-slicing
// with other work does not inflate.
#pragma once

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <vector>

namespace mm::bench {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// CPU time of this process, all threads, ms.
inline double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

// CPU time (user + system) of the children waited for so far, ms.
inline double children_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  auto ms = [](const timeval& t) { return double(t.tv_sec) * 1e3 + double(t.tv_usec) * 1e-3; };
  return ms(u.ru_utime) + ms(u.ru_stime);
}

struct Timing {
  double wall_ms = 0, cpu_ms = 0;  // medians over the runs, each on its own
};

// Median wall and CPU time of `f()` over `reps` calls, ms; `children`: count
// the CPU time of subprocesses instead of this process's.
template <class F>
Timing median_timing(int reps, F&& f, bool children = false) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < reps; ++r) {
    const double c0 = children ? children_cpu_ms() : process_cpu_ms();
    const auto t0 = Clock::now();
    f();
    wall.push_back(ms_since(t0));
    cpu.push_back((children ? children_cpu_ms() : process_cpu_ms()) - c0);
  }
  return {median(wall), median(cpu)};
}

// How many timed runs fit a measurement's budget, given one run's time:
// `reps`, but no fewer than 3 (nor more than `reps`) when runs are long, so
// slow configurations (one block per pixel) do not take minutes each.
inline int reps_within(double one_run_ms, int reps, double budget_ms = 4000) {
  const int fit = one_run_ms > 0 ? int(budget_ms / one_run_ms) : reps;
  return std::min(reps, std::max(3, fit));
}

// Median wall time only.
template <class F>
double median_ms(int reps, F&& f) {
  return median_timing(reps, f).wall_ms;
}

}  // namespace mm::bench
