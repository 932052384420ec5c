// mmdec's command line: the options, parsed into one struct.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "common/motion_blur.h"

namespace mm::cli {

struct MmdecOptions {
  std::string input;             // the stream (.mmv)
  std::string out_dir;           // -o: PNG directory, or the PNG file of a --t view
  std::string y4m_path;          // --y4m FILE, "-" for stdout
  bool md5 = false;              // --md5
  std::string verify_path;       // --verify FILE
  std::string psnr_json;         // --psnr transforms.json
  std::string json_path;         // --json (with --psnr)
  std::string frames_text;       // --frames A:B
  std::optional<double> view_t;  // --t
  std::uint32_t view_face = 0;   // --face
  std::string camera_json;       // --camera: views of these cameras
  int threads = 0;               // --threads (0: automatic)
  int downsample = 1;            // --downsample K
  int motion_blur = 1;           // --motion-blur: a fixed N, or 0 for auto
  AdaptiveBlur blur_rule;        // --motion-blur auto:STEP
  std::string background_path;   // --background
  bool quiet = false;            // -q

  bool blurring() const { return motion_blur != 1; }
  bool hashing() const { return md5 || !verify_path.empty(); }
};

// Parses the command line into `options`. Returns nullopt to go on, or the
// exit status when mmdec should stop here: 0 after --help, 2 (or CLI11's
// code) after a usage error, which has been printed.
std::optional<int> parse_mmdec_options(int argc, char** argv, MmdecOptions& options);

}  // namespace mm::cli
