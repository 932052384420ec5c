// mmenc's command line: the options, parsed into the encoder's settings.
#pragma once

#include <optional>
#include <string>

#include "mm/encoder/sequence_encoder.h"

namespace mm::cli {

struct MmencOptions {
  std::string input;            // transforms.json
  std::string output;           // -o
  std::string stats_path;       // --stats
  std::string frames_text;      // --frames A:B
  double bitrate_kbps = 0;      // --bitrate (0: none)
  int lattice_step = 2;         // --lattice-step
  bool no_lattice = false;      // --no-lattice
  bool quiet = false;           // -q
  int jobs = 0;                 // --jobs (0: one stream, no segments; mmenc_jobs.h)
  int segments = 0;             // --segments (0: as many as --jobs)
  int segment_min = 0;          // --segment-min (0: 3 keyframe spacings)
  bool print_segments = false;  // --print-segments
  // Render less (issue 18): frames without colour are cameras only.
  std::string keyframes_text;          // --keyframes LIST (input frame numbers)
  std::string masks_dir;               // --write-masks DIR
  std::string sent_pixels_dir;         // --sent-pixels DIR
  mm::enc::SequenceSettings settings;  // everything else (target_bytes is set from the input)
};

// Parses the command line into `options`. Returns nullopt to go on, or the
// exit status when mmenc should stop here: 0 after --help, 2 (or CLI11's
// code) after a usage error, which has been printed.
std::optional<int> parse_mmenc_options(int argc, char** argv, MmencOptions& options);

}  // namespace mm::cli
