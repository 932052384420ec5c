#include "mmbench_options.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace mm::bench {
namespace {

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ','))
    if (!part.empty()) out.push_back(part);
  return out;
}

bool parse_size(const std::string& text, FrameSize& size) {
  char x = 0, rest = 0;
  std::istringstream in(text);
  return bool(in >> size.width >> x >> size.height) && x == 'x' && !(in >> rest) && size.width >= 16 &&
         size.height >= 16 && size.width <= 8192 && size.height <= 8192;
}

// The directory of this executable: the tools are built next to it.
std::string own_directory() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

}  // namespace

std::optional<Options> parse_options(int argc, char** argv, int& exit_code) {
  CLI::App app{
      "mmbench: in-between decode time against error for the morph-map decoder, the per-pixel "
      "Z-buffer warp, OpenCV warpFrame + inpaint and ffmpeg minterpolate, on arcs of the museum scene; "
      "a floor pass, goals, decoder peak memory and encoder speed",
      "mmbench"};
  std::string sizes = "256x256,1280x720,1920x1080", paths = "slide,orbit,dolly,pan",
              thresholds = "0,0.5,1,2,4";
  Options o;
  bool quick = false, no_peers = false, no_memory = false, no_encoder_speed = false, threshold0_all = false;
  app.add_option("--sizes", sizes, "Frame sizes WxH,...")->capture_default_str();
  app.add_option("--paths", paths, "mmscene paths NAME,...")->capture_default_str();
  app.add_option("--thresholds", thresholds, "Quadtree thresholds, px")->capture_default_str();
  app.add_option("--spacing", o.spacing, "Keyframe spacing in frames (of a 60-frame path)")
      ->capture_default_str()
      ->check(CLI::Range(2, 59));
  app.add_option("--reps", o.reps, "Timed repetitions per in-process measurement (median)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--peer-reps", o.peer_reps, "Timed repetitions per ffmpeg run (median)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app.add_option("--csv", o.csv, "Write one row per measurement to FILE");
  app.add_option("--png", o.png, "Write the time-vs-PSNR plot to FILE");
  app.add_flag("--quick", quick,
               "Smoke run: 256x256, slide and dolly, thresholds 1 and 4, spacing 4, 2 reps (memory and "
               "encoder speed are measured at the largest of --sizes, here 256x256)");
  app.add_flag("--threshold0-all", threshold0_all, "Encode threshold 0 at every size (slow at 1920x1080)");
  app.add_flag("--no-peers", no_peers, "Skip zbuffer, opencv-warpframe and minterpolate");
  app.add_flag("--no-memory", no_memory, "Skip the mmdec peak-memory run");
  app.add_flag("--no-encoder-speed", no_encoder_speed, "Skip the encoder-speed figures");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    exit_code = app.exit(e);
    return std::nullopt;
  }
  if (quick) {
    sizes = "256x256";
    paths = "slide,dolly";
    thresholds = "1,4";
    o.spacing = 4;
    o.reps = 2;
    o.peer_reps = 1;
    o.floor_reps = 11;
  }
  for (const std::string& s : split_list(sizes)) {
    FrameSize size;
    if (!parse_size(s, size)) {
      std::fprintf(stderr, "mmbench: --sizes: '%s' is not WxH with 16 <= W,H <= 8192\n", s.c_str());
      exit_code = 2;
      return std::nullopt;
    }
    o.sizes.push_back(size);
  }
  o.paths = split_list(paths);
  for (const std::string& t : split_list(thresholds)) {
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (*end != 0 || !(v >= 0)) {
      std::fprintf(stderr, "mmbench: --thresholds: '%s' is not a number >= 0\n", t.c_str());
      exit_code = 2;
      return std::nullopt;
    }
    o.thresholds.push_back(v);
  }
  if (o.sizes.empty() || o.paths.empty() || o.thresholds.empty()) {
    std::fprintf(stderr, "mmbench: --sizes, --paths and --thresholds need at least one entry each\n");
    exit_code = 2;
    return std::nullopt;
  }
  if (threshold0_all) o.threshold0_max_pixels = -1;
  o.peers = !no_peers;
  o.memory = !no_memory;
  o.encoder_speed = !no_encoder_speed;
  o.tool_dir = own_directory();
  return o;
}

}  // namespace mm::bench
