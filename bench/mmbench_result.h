// One measurement of mmbench: a method decoding the in-betweens of one arc
// (or of every path at one size, path "all"), its time per frame and error.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mm/common/image.h"

namespace mm::bench {

inline constexpr double kNa = std::numeric_limits<double>::quiet_NaN();

// Squared error summed over the RGB samples of several frames, so the PSNR
// of a set is that of its total error (a mean of per-frame dB would hide bad
// frames behind good ones).
struct ErrorSum {
  double sse = 0;
  double samples = 0;
  void add(const RgbImage& test, const RgbImage& truth);
  void add(const ErrorSum& other) {
    sse += other.sse;
    samples += other.samples;
  }
  double psnr_db() const {
    if (samples == 0) return kNa;
    if (sse == 0) return std::numeric_limits<double>::infinity();
    return 10.0 * std::log10(255.0 * 255.0 * samples / sse);
  }
};

struct Measurement {
  std::string method;  // mm, zbuffer, opencv-warpframe, minterpolate
  std::string path;    // or "all"
  int width = 0, height = 0;
  double threshold = kNa;  // mm only
  std::string mode;        // mm: nearest or bilinear
  int threads = 0;         // 0: not applicable (a subprocess)
  double blocks_per_pixel = kNa;
  double decode_ms = kNa;  // wall time per in-between frame, median over repetitions
  double floor_ms = kNa;   // the floor pass at this size (from memory), same run
  ErrorSum error;
  // Shown in the table, not in the CSV.
  double cpu_ms = kNa;          // CPU time per in-between frame (all threads), median
  double floor_hot_ms = kNa;    // the floor pass on frames already in the caches
  int motion_model = -1;        // mm: the model the encoder chose (auto)
  double encode_ms = kNa;       // mm: encode_arc, once
  double net_ms = kNa;          // minterpolate: per frame, less the same ffmpeg pipeline without it
  bool threads_differ = false;  // mm: output bytes depended on the thread count (must never happen)

  std::string size() const { return std::to_string(width) + "x" + std::to_string(height); }
  double psnr_db() const { return error.psnr_db(); }
  // A configuration: everything but the path.
  bool same_config(const Measurement& o) const;
};

// Per size and configuration, the paths combined: mean time per frame over
// the paths (each path has as many in-betweens), PSNR of the summed error.
std::vector<Measurement> combine_paths(const std::vector<Measurement>& rows);

void write_csv(const std::string& file, const std::vector<Measurement>& rows);

}  // namespace mm::bench
