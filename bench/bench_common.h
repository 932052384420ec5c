// What the benchmark programs share: running other programs through /bin/sh,
// medians of timed runs, raw rgb24 frames, number formatting, CSV output and
// handing a CSV to plot.py, which draws every chart.
#pragma once

#include <algorithm>
#include <chrono>
#include <limits>
#include <string>
#include <vector>

#include "mm/common/image.h"

namespace mm::bench {

inline constexpr double kNa = std::numeric_limits<double>::quiet_NaN();

// `text` as one /bin/sh word.
std::string quote(const std::string& text);
// Runs `command` with its stdout sent to our stderr (stdout holds the report)
// and returns its wall time, s. Throws std::runtime_error naming the command
// if it cannot start, exits non-zero or dies from a signal.
double run(const std::string& command);
// Runs `command` and returns its stdout (bytes); throws like run(), with it.
std::string capture(const std::string& command);
// Where this executable is: the project's other programs are built next to it.
std::string executable_dir();

// "WxH" with 16 <= W, H <= 8192.
bool parse_size(const std::string& text, int& width, int& height);

// Raw rgb24 frames, as ffmpeg's rawvideo reads and writes them.
void write_raw(const std::string& file, const std::vector<const RgbImage*>& frames, bool append = false);
std::vector<RgbImage> split_raw(const std::string& bytes, int width, int height);  // drops a partial frame
// Exactly `count` frames or it throws, so a decoder that drops or repeats
// frames cannot go unnoticed.
std::vector<RgbImage> read_raw(const std::string& file, int width, int height, std::size_t count);

// RGB PSNR of a sequence from its summed squared error (mm::analysis::PsnrAccumulator).
double sequence_psnr(const std::vector<RgbImage>& test, const std::vector<RgbImage>& reference);

// printf "%.*f" / "%g" of v, or `na` when it does not apply (NaN).
std::string fixed(double v, int decimals, const char* na = "-");
std::string general(double v, const char* na = "-");

// Writes `rows` (the first is the header); fields holding a comma or a quote
// are quoted. Throws if it cannot write.
void write_csv(const std::string& file, const std::vector<std::vector<std::string>>& rows);
// Draws `csv` as `png` with plot.py when python3 has matplotlib; otherwise
// prints the command to run later.
void plot(const std::string& csv, const std::string& png);

// Timing. The machine is shared, so every figure is the median of several
// runs: a neighbour's burst lands in a few runs, not in the median. Beside
// the wall time, the CPU time of the same runs (this process's threads, or
// the children waited for), which time-slicing does not inflate.
using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
double median(std::vector<double> v);
double process_cpu_ms();
double thread_cpu_ms();
double children_cpu_ms();

struct Timing {
  double wall_ms = 0, cpu_ms = 0;  // medians over the runs, each on its own
};

// `children`: count the CPU time of subprocesses instead of this process's.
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

// `reps`, but no fewer than 3 when runs are long, so slow configurations
// (one block per pixel) stay within a budget instead of taking minutes each.
inline int reps_within(double one_run_ms, int reps, double budget_ms = 4000) {
  const int fit = one_run_ms > 0 ? int(budget_ms / one_run_ms) : reps;
  return std::min(reps, std::max(3, fit));
}

}  // namespace mm::bench
