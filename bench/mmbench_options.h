// mmbench's command line: which sizes, paths and repetitions to measure, and
// where to write the CSV and the plot.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace mm::bench {

struct FrameSize {
  int width = 0, height = 0;
  std::string text() const { return std::to_string(width) + "x" + std::to_string(height); }
  long long pixels() const { return (long long)width * height; }
};

struct Options {
  std::vector<FrameSize> sizes;
  std::vector<std::string> paths;
  std::vector<double> thresholds;
  int spacing = 8;    // keyframes at frames 0 and spacing of a 60-frame path
  int reps = 7;       // timed repetitions per measurement (median kept)
  int peer_reps = 3;  // the same for the subprocess peers, which take seconds per run
  int floor_reps = 31;
  // Threshold 0 makes one block per pixel nearly everywhere; encoding it is
  // skipped above this many pixels so a default run stays within minutes.
  long long threshold0_max_pixels = 1280LL * 720;
  bool peers = true, memory = true, encoder_speed = true;
  std::string csv, png;
  std::string tool_dir;  // where mmscene, mmenc and mmdec are
};

// Parses argv; prints help or an error and returns nullopt (with `exit_code`
// set) when the program should stop.
std::optional<Options> parse_options(int argc, char** argv, int& exit_code);

}  // namespace mm::bench
