// mmbench's measurements: a method decoding the in-betweens of one arc (or of
// every path at one size, path "all"), its time per frame and error; and the
// functions that measure, print and write them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bench_common.h"
#include "mm/analysis/metrics.h"
#include "museum_arc.h"

namespace mm::bench {

// Encoder settings for every mm row: motion_model -1 (auto: whichever of the
// polynomial and projective models places the blocks closer).
inline constexpr int kMotionModel = -1;

struct Options {
  std::vector<std::string> sizes = {"256x256", "1280x720", "1920x1080"};
  std::vector<std::string> paths = {"slide", "orbit", "dolly", "pan"};
  std::vector<double> thresholds = {0, 0.5, 1, 2, 4};
  int spacing = 8;    // keyframes at frames 0 and spacing of a 60-frame path
  int reps = 7;       // timed repetitions per measurement (median kept)
  int peer_reps = 3;  // the same for the subprocess peers, which take seconds per run
  int floor_reps = 31;
  // Threshold 0 makes one block per pixel nearly everywhere; encoding it is
  // skipped above this many pixels so a default run stays within minutes.
  long long threshold0_max_pixels = 1280LL * 720;
  bool peers = true, memory = true, encoder_speed = true;
  std::string csv, png, tool_dir;  // tool_dir: where mmscene, mmenc and mmdec are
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
  // Summed over the in-betweens, so a set's PSNR is that of its total error
  // (a mean of per-frame dB would hide bad frames behind good ones).
  analysis::PsnrAccumulator error;
  // Shown in the table, not in the CSV.
  double cpu_ms = kNa;          // CPU time per in-between frame (all threads), median
  double floor_hot_ms = kNa;    // the floor pass on frames already in the caches
  int motion_model = -1;        // mm: the model the encoder chose (auto)
  double encode_ms = kNa;       // mm: encode_arc, once
  double net_ms = kNa;          // minterpolate: per frame, less the same ffmpeg pipeline without it
  bool threads_differ = false;  // mm: output bytes depended on the thread count (must never happen)

  std::string size() const { return std::to_string(width) + "x" + std::to_string(height); }
  double psnr_db() const { return error.total().rgb; }
};

// Where a decoded in-between's time goes: synthesize's stages (clear the
// layers, draw the blocks, merge the layers, fill the holes) on one thread.
struct StageTimes {
  std::string path, mode;
  int width = 0, height = 0;
  double threshold = 0;
  double blocks = 0;
  double hole_share = 0;  // uncovered pixels before the fill, over all pixels
  // Per in-between, medians, CPU time of this thread, ms.
  double reset_ms = 0, draw_ms = 0, merge_ms = 0, fill_ms = 0;
};

// A row with these fields set, the rest unmeasured.
Measurement measurement(const char* method, const std::string& path, const RgbImage& frame, int threads);

// The floor: the least any in-between synthesis from two keyframes must do,
// read both frames and write one. cold: with the caches flushed before each
// run, as a decoder's working set (many frames) is far larger than them;
// hot: the frames already in the caches, for comparison. Medians, ms.
struct Floor {
  double cold_ms = 0, hot_ms = 0;
};
Floor measure_floor(const RgbImage& a, const RgbImage& b, int reps);

// The codec: four rows (nearest and bilinear, 1 and 2 threads). `t` receives
// the encoder's t per in-between (1/65536); `stages` the decoder stages.
std::vector<Measurement> measure_codec(const testing::MuseumArc& arc, const std::string& path,
                                       double threshold, int reps, std::vector<std::uint32_t>& t,
                                       std::vector<StageTimes>& stages);
// The peers, on the same frames.
Measurement measure_zbuffer(const testing::MuseumArc& arc, const std::string& path,
                            const std::vector<std::uint32_t>& t, int reps);
Measurement measure_warpframe(const testing::MuseumArc& arc, const std::string& path, int reps);
Measurement measure_minterpolate(const testing::MuseumArc& arc, const std::string& path,
                                 const std::string& dir, int reps);

// Encoder speed on the arcs of one size: encode_arc and keyframe coding (AV1
// intra) apart, beside x265 -preset medium on the same frames.
class EncoderSpeed {
 public:
  EncoderSpeed(std::string dir, int reps) : dir_(std::move(dir)), reps_(reps) {}
  void add(const testing::MuseumArc& arc);  // times it, keeps its frames for x265
  void report() const;                      // runs x265, prints every figure

 private:
  std::string raw_file() const { return dir_ + "/x265_in.rgb"; }
  std::string dir_;
  int reps_;
  int width_ = 0, height_ = 0, arcs_ = 0, frames_ = 0, inbetweens_ = 0, keyframes_ = 0;
  double arc_ms_ = 0, keyframe_ms_ = 0;  // sums of per-arc / per-keyframe medians
};

// mmdec's peak resident memory on a stream rendered and encoded by the tools.
void report_decoder_memory(const Options& o, const std::string& size, const std::string& dir);

// Per size and configuration, the paths combined: mean time per frame over
// the paths (each has as many in-betweens), PSNR of the summed error.
std::vector<Measurement> combine_paths(const std::vector<Measurement>& rows);
void print_table(const std::vector<Measurement>& rows, const std::vector<Measurement>& combined);
void print_pareto(const std::vector<Measurement>& combined);
void print_goals(const std::vector<Measurement>& combined);
void print_stages(const std::vector<StageTimes>& stages);
void write_measurements(const std::string& file, const std::vector<Measurement>& rows);

}  // namespace mm::bench
