#include "mmdec_options.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>

namespace mm::cli {
namespace {

void add_output_options(CLI::App& app, MmdecOptions& o) {
  app.add_option("input", o.input, "Stream (.mmv)")->required();
  app.add_option("-o,--output", o.out_dir,
                 "Write one PNG per frame into this directory (000000.png, ...); "
                 "with --t, the PNG file of the view");
  app.add_option("--y4m", o.y4m_path, "Write YUV4MPEG2 (4:4:4, BT.709 limited) to FILE, or - for stdout");
  app.add_flag("--md5", o.md5, "Print '<md5>  <frame>' per frame (MD5 of the RGB bytes, spec.md 5.5)");
  app.add_option("--verify", o.verify_path, "Check frames against an MD5 file; exit 1 at the first mismatch");
  app.add_option("--psnr", o.psnr_json,
                 "Compare with the originals of this transforms.json (per frame and mean)");
  app.add_option("--json", o.json_path, "With --psnr: write the per-frame figures as JSON");
  app.add_option("--frames", o.frames_text, "Only frames A:B (inclusive; A: or :B leave one end open)");
  app.add_option("--t", o.view_t,
                 "Synthesise the view of --face at this t in [0, 1] instead of coded frames");
  app.add_option("--face", o.view_face, "Face for --t")->capture_default_str();
  app.add_option(
      "--camera", o.camera_json,
      "Views of the cameras of a transforms.json-style FILE (pose and intrinsics, w and h; no images): "
      "-o DIR gets DIR/view_NNNNN.png, --md5 prints their MD5s (docs/api.md: views of any camera)");
  app.add_option("--threads", o.threads, "Decoder threads (0: automatic); never changes the output");
}

void add_filter_options(CLI::App& app, MmdecOptions& o, std::string& motion_blur_text) {
  app.add_option("--downsample", o.downsample,
                 "Box-filter K x K pixels into one after decoding (anti-aliasing after morphing: encode "
                 "renders K times the size, unfiltered); applies to -o, --y4m, --psnr")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--motion-blur", motion_blur_text,
                 "N, auto or auto:STEP. Integrate each frame over its exposure from N views spaced evenly "
                 "across it (paper 4.2; a box filter in time); applies to -o, --y4m, --psnr. auto picks N "
                 "per frame from the largest block offset: N = ceil(D / STEP) in [1, 64], D the longest "
                 "path in pixels any block travels during the frame's exposure, STEP 1 px unless given "
                 "(so sub-frames are at most STEP apart anywhere; a still camera gets N = 1)")
      ->capture_default_str();
  app.add_option("--background", o.background_path,
                 "A stream with alpha (a sprite): -o writes it composited over this image (of the frame "
                 "size) instead of as RGBA PNGs");
  app.add_flag("-q,--quiet", o.quiet, "No progress or summary on stderr");
}

// --motion-blur: N in [1, 256], or auto (motion_blur 0) with an optional
// STEP in pixels. False, with the message printed, for anything else.
bool parse_motion_blur(const std::string& m, MmdecOptions& o) {
  char* end = nullptr;
  if (m == "auto" || m.rfind("auto:", 0) == 0) {
    o.motion_blur = 0;
    if (m.size() > 4) {
      o.blur_rule.step_px = std::strtod(m.c_str() + 5, &end);
      if (end == m.c_str() + 5 || *end || !(o.blur_rule.step_px >= 0.05 && o.blur_rule.step_px <= 1000)) {
        std::fprintf(stderr, "mmdec: --motion-blur %s: STEP must be a number of pixels in [0.05, 1000]\n",
                     m.c_str());
        return false;
      }
    }
    return true;
  }
  const long n = std::strtol(m.c_str(), &end, 10);
  if (m.empty() || *end || n < 1 || n > 256) {
    std::fprintf(stderr, "mmdec: --motion-blur %s: expected N in [1, 256], auto or auto:STEP\n", m.c_str());
    return false;
  }
  o.motion_blur = int(n);
  return true;
}

}  // namespace

std::optional<int> parse_mmdec_options(int argc, char** argv, MmdecOptions& options) {
  CLI::App app{"mmdec: decode a morph-map stream to PNG frames, Y4M, MD5s, or PSNR against the originals",
               "mmdec"};
  std::string motion_blur_text = "1";
  add_output_options(app, options);
  add_filter_options(app, options, motion_blur_text);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (!parse_motion_blur(motion_blur_text, options)) return 2;
  return std::nullopt;
}

}  // namespace mm::cli
