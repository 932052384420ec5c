// mmdec: a morph-map stream in; PNG frames, YUV4MPEG2, per-frame MD5s or
// PSNR against the original renders out. Built only on the public C API.
#include "mmdec/mmdec.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli_util.h"
#include "common/downsample.h"
#include "common/md5.h"
#include "common/motion_blur.h"
#include "common/y4m_writer.h"
#include "input/sequence_reader.h"
#include "io/image_io.h"
#include "mm/encoder/metrics.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::size_t bytes_per_pixel(const MmdecPicture& p) {
  return p.format == MMDEC_PIXEL_RGBA32 ? 4 : 3;
}

// The picture as an mm::RgbImage (a copy: pictures may have a stride); a
// sprite's (RGBA32) without its alpha: the sprite over black.
mm::RgbImage to_image(const MmdecPicture& p) {
  mm::RgbImage img(int(p.width), int(p.height));
  const std::size_t bpp = bytes_per_pixel(p);
  for (std::uint32_t y = 0; y < p.height; ++y)
    for (std::uint32_t x = 0; x < p.width; ++x)
      std::copy_n(p.data + std::ptrdiff_t(y) * p.stride + std::ptrdiff_t(x * bpp), 3, img.at(int(x), int(y)));
  return img;
}

// A sprite's alpha plane (width * height values); empty for RGB24 pictures.
std::vector<std::uint8_t> alpha_of(const MmdecPicture& p) {
  std::vector<std::uint8_t> alpha;
  if (p.format != MMDEC_PIXEL_RGBA32) return alpha;
  alpha.reserve(std::size_t(p.width) * p.height);
  for (std::uint32_t y = 0; y < p.height; ++y)
    for (std::uint32_t x = 0; x < p.width; ++x)
      alpha.push_back(p.data[std::ptrdiff_t(y) * p.stride + 4 * x + 3]);
  return alpha;
}

// -o: `rgb` (what is shown of the picture `p`) as a PNG; a sprite's with its
// alpha, or composited over `background` (alpha 255: the sprite, 0: the
// background) when one is given.
void write_shown_png(const fs::path& path, const mm::RgbImage& rgb, const MmdecPicture& p,
                     const mm::RgbImage* background) {
  const std::vector<std::uint8_t> alpha = alpha_of(p);
  if (alpha.size() != rgb.pixels.size() / 3) return mm::io::write_png(path, rgb);  // filtered: no alpha
  if (!background) return mm::io::write_png(path, rgb, alpha);
  mm::RgbImage out = *background;
  for (std::size_t i = 0; i < alpha.size(); ++i)
    if (alpha[i]) std::copy_n(&rgb.pixels[3 * i], 3, &out.pixels[3 * i]);
  mm::io::write_png(path, out);
}

// MD5 of the visible area: rows top to bottom, R, G, B (and A, for a stream
// with alpha) per pixel (spec.md 5.5).
std::string picture_md5(const MmdecPicture& p) {
  return mm::cli::md5_of_rows(p.data, p.stride, std::size_t(p.width) * bytes_per_pixel(p), p.height);
}

struct Md5Expectation {
  std::vector<std::pair<std::uint32_t, std::string>> lines;
};

bool read_md5_file(const std::string& path, Md5Expectation& out, std::string& error) {
  std::ifstream in(path);
  if (!in) return error = path + ": cannot open", false;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string md5;
    long long frame = -1;
    if (!(ls >> md5 >> frame) || md5.size() != 32 || frame < 0)
      return error = path + ":" + std::to_string(n) + ": expected '<md5>  <frame>'", false;
    out.lines.emplace_back(std::uint32_t(frame), md5);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mmdec: decode a morph-map stream to PNG frames, Y4M, MD5s, or PSNR against the originals",
               "mmdec"};
  std::string input, out_dir, y4m_path, md5_path, verify_path, psnr_json, json_path, frames_text;
  bool md5 = false, quiet = false;
  int threads = 0;
  std::optional<double> view_t;
  std::uint32_t view_face = 0;
  app.add_option("input", input, "Stream (.mmv)")->required();
  app.add_option("-o,--output", out_dir,
                 "Write one PNG per frame into this directory (000000.png, ...); "
                 "with --t, the PNG file of the view");
  app.add_option("--y4m", y4m_path, "Write YUV4MPEG2 (4:4:4, BT.709 limited) to FILE, or - for stdout");
  app.add_flag("--md5", md5, "Print '<md5>  <frame>' per frame (MD5 of the RGB bytes, spec.md 5.5)");
  app.add_option("--verify", verify_path, "Check frames against an MD5 file; exit 1 at the first mismatch");
  app.add_option("--psnr", psnr_json,
                 "Compare with the originals of this transforms.json (per frame and mean)");
  app.add_option("--json", json_path, "With --psnr: write the per-frame figures as JSON");
  app.add_option("--frames", frames_text, "Only frames A:B (inclusive; A: or :B leave one end open)");
  app.add_option("--t", view_t, "Synthesise the view of --face at this t in [0, 1] instead of coded frames");
  app.add_option("--face", view_face, "Face for --t")->capture_default_str();
  app.add_option("--threads", threads, "Decoder threads (0: automatic); never changes the output");
  int downsample = 1;
  app.add_option("--downsample", downsample,
                 "Box-filter K x K pixels into one after decoding (anti-aliasing after morphing: encode "
                 "renders K times the size, unfiltered); applies to -o, --y4m, --psnr")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  std::string motion_blur_text = "1";
  app.add_option("--motion-blur", motion_blur_text,
                 "N, auto or auto:STEP. Integrate each frame over its exposure from N views spaced evenly "
                 "across it (paper 4.2; a box filter in time); applies to -o, --y4m, --psnr. auto picks N "
                 "per frame from the largest block offset: N = ceil(D / STEP) in [1, 64], D the longest "
                 "path in pixels any block travels during the frame's exposure, STEP 1 px unless given "
                 "(so sub-frames are at most STEP apart anywhere; a still camera gets N = 1)")
      ->capture_default_str();
  std::string background_path;
  app.add_option("--background", background_path,
                 "A stream with alpha (a sprite): -o writes it composited over this image (of the frame "
                 "size) instead of as RGBA PNGs");
  app.add_flag("-q,--quiet", quiet, "No progress or summary on stderr");
  CLI11_PARSE(app, argc, argv);
  int motion_blur = 1;  // fixed N; 0: adaptive
  mm::cli::AdaptiveBlur blur_rule;
  {
    const std::string& m = motion_blur_text;
    char* end = nullptr;
    if (m == "auto" || m.rfind("auto:", 0) == 0) {
      motion_blur = 0;
      if (m.size() > 4) {
        blur_rule.step_px = std::strtod(m.c_str() + 5, &end);
        if (end == m.c_str() + 5 || *end || !(blur_rule.step_px >= 0.05 && blur_rule.step_px <= 1000)) {
          std::fprintf(stderr, "mmdec: --motion-blur %s: STEP must be a number of pixels in [0.05, 1000]\n",
                       m.c_str());
          return 2;
        }
      }
    } else {
      const long n = std::strtol(m.c_str(), &end, 10);
      if (m.empty() || *end || n < 1 || n > 256) {
        std::fprintf(stderr, "mmdec: --motion-blur %s: expected N in [1, 256], auto or auto:STEP\n",
                     m.c_str());
        return 2;
      }
      motion_blur = int(n);
    }
  }
  const bool blurring = motion_blur != 1;

  std::vector<std::uint8_t> bytes;
  try {
    bytes = mm::io::read_binary_file(input);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmdec: %s\n", e.what());
    return 1;
  }
  MmdecSettings settings;
  mmdec_default_settings(&settings);
  settings.n_threads = threads;
  settings.output_alpha = blurring ? 0 : 1;  // a sprite's pictures with alpha (blurred frames are RGB)
  MmdecContext* ctx = nullptr;
  if (const int r = mmdec_open(&ctx, bytes.data(), bytes.size(), &settings); r < 0) {
    std::fprintf(stderr, "mmdec: %s: %s\n", input.c_str(),
                 ctx ? mmdec_last_error(ctx) : mmdec_error_string(r));
    mmdec_close(&ctx);
    return 1;
  }
  MmdecStreamInfo info;
  mmdec_get_info(ctx, &info);
  std::optional<mm::RgbImage> background;
  if (!background_path.empty()) {
    try {
      background = mm::io::read_rgb8(background_path);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mmdec: %s\n", e.what());
      mmdec_close(&ctx);
      return 1;
    }
    if (!info.has_alpha || downsample > 1 || blurring || std::uint32_t(background->width) != info.width ||
        std::uint32_t(background->height) != info.height) {
      std::fprintf(stderr,
                   "mmdec: --background needs a stream with alpha, a %ux%u image, and no --downsample or "
                   "--motion-blur\n",
                   info.width, info.height);
      mmdec_close(&ctx);
      return 2;
    }
  }
  const mm::RgbImage* backdrop = background ? &*background : nullptr;
  int status = 0;
  if ((downsample > 1 || blurring) && (md5 || !verify_path.empty())) {
    std::fprintf(
        stderr, "mmdec: --md5 and --verify hash the decoded pictures; drop --downsample and --motion-blur\n");
    mmdec_close(&ctx);
    return 2;
  }
  if (downsample > 1) {
    if (info.width % std::uint32_t(downsample) || info.height % std::uint32_t(downsample)) {
      std::fprintf(stderr, "mmdec: --downsample %d does not divide %s's frame size %ux%u\n", downsample,
                   input.c_str(), info.width, info.height);
      mmdec_close(&ctx);
      return 2;
    }
  }
  // What the frames are shown as: decoded, then filtered when asked.
  auto shown = [&](const MmdecPicture& p) { return mm::cli::box_downsample(to_image(p), downsample); };
  const std::uint32_t out_width = info.width / std::uint32_t(downsample),
                      out_height = info.height / std::uint32_t(downsample);

  if (view_t) {
    if (!(*view_t >= 0.0 && *view_t <= 1.0)) {
      std::fprintf(stderr, "mmdec: --t %g is outside [0, 1]\n", *view_t);
      mmdec_close(&ctx);
      return 2;
    }
    MmdecPicture pic;
    const std::uint32_t t = std::uint32_t(std::lround(*view_t * 65536.0));
    if (mmdec_synthesize(ctx, view_face, t, &pic) < 0) {
      std::fprintf(stderr, "mmdec: %s: %s\n", input.c_str(), mmdec_last_error(ctx));
      mmdec_close(&ctx);
      return 1;
    }
    if (md5) std::printf("%s  face%u@%u\n", picture_md5(pic).c_str(), view_face, t);
    try {
      if (!out_dir.empty()) write_shown_png(out_dir, shown(pic), pic, backdrop);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mmdec: %s\n", e.what());
      status = 1;
    }
    mmdec_picture_unref(&pic);
    mmdec_close(&ctx);
    return status;
  }

  std::uint32_t first = 0, last = info.frame_count - 1;
  if (!frames_text.empty()) {
    const auto range = mm::cli::parse_range(frames_text, info.frame_count);
    if (!range) {
      std::fprintf(stderr, "mmdec: --frames '%s' is not a range inside 0:%u\n", frames_text.c_str(),
                   info.frame_count - 1);
      mmdec_close(&ctx);
      return 2;
    }
    std::tie(first, last) = *range;
  }

  mm::cli::MotionExtent motion;
  if (motion_blur == 0) {
    std::string error;
    if (!motion.open(bytes.data(), bytes.size(), error)) {
      std::fprintf(stderr, "mmdec: %s: %s\n", input.c_str(), error.c_str());
      mmdec_close(&ctx);
      return 1;
    }
  }
  std::size_t blur_views = 0, blur_frames = 0;
  int blur_min = 0, blur_max = 0;

  Md5Expectation expected;
  if (!verify_path.empty()) {
    std::string error;
    if (!read_md5_file(verify_path, expected, error)) {
      std::fprintf(stderr, "mmdec: %s\n", error.c_str());
      mmdec_close(&ctx);
      return 2;
    }
  }
  std::optional<mm::input::SequenceInfo> originals;
  try {
    if (!psnr_json.empty()) {
      originals = mm::input::read_sequence(psnr_json);
      if (originals->frames.size() != info.frame_count || std::uint32_t(originals->width) != out_width ||
          std::uint32_t(originals->height) != out_height) {
        std::fprintf(stderr, "mmdec: %s does not describe this stream's %u frames of %ux%u\n",
                     psnr_json.c_str(), info.frame_count, out_width, out_height);
        mmdec_close(&ctx);
        return 2;
      }
    }
    if (!out_dir.empty()) fs::create_directories(out_dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmdec: %s\n", e.what());
    mmdec_close(&ctx);
    return 1;
  }

  std::FILE* y4m_file = nullptr;
  std::string y4m_tmp;
  if (!y4m_path.empty()) {
    if (y4m_path == "-") {
      y4m_file = stdout;
    } else {
      y4m_tmp = y4m_path + ".part";
      y4m_file = std::fopen(y4m_tmp.c_str(), "wb");
      if (!y4m_file) {
        std::fprintf(stderr, "mmdec: %s: cannot create\n", y4m_tmp.c_str());
        mmdec_close(&ctx);
        return 1;
      }
    }
  }
  mm::cli::Y4mWriter y4m(y4m_file, int(out_width), int(out_height), int(info.frame_rate_num),
                         int(info.frame_rate_den));
  // stdout carries the Y4M stream when asked to, so reports go to stderr then.
  std::FILE* report = y4m_file == stdout ? stderr : stdout;

  mm::enc::PsnrAccumulator psnr_all, psnr_keys, psnr_between;
  nlohmann::json per_frame = nlohmann::json::array();
  double ms_keys = 0, ms_between = 0;
  std::size_t n_keys = 0, n_between = 0;
  mm::cli::Progress bar("mmdec", !quiet && isatty(STDERR_FILENO) != 0 && !md5);
  std::size_t verified = 0;
  for (std::uint32_t i = first; i <= last && status == 0; ++i) {
    MmdecFrameInfo fi;
    mmdec_get_frame_info(ctx, i, &fi);
    MmdecPicture pic;
    const auto t0 = Clock::now();
    if (mmdec_decode_frame(ctx, i, &pic) < 0) {
      std::fprintf(stderr, "mmdec: %s: frame %u: %s\n", input.c_str(), i, mmdec_last_error(ctx));
      status = 1;
      break;
    }
    mm::RgbImage blurred;
    int sub_frames = motion_blur;
    double largest_offset = 0;
    if (motion_blur == 0) {
      sub_frames = mm::cli::adaptive_sub_frames(ctx, info, motion, i, blur_rule, &largest_offset);
      blur_min = blur_frames ? std::min(blur_min, sub_frames) : sub_frames;
      blur_max = std::max(blur_max, sub_frames);
    }
    if (blurring) {
      blur_views += std::size_t(sub_frames);
      ++blur_frames;
    }
    if (sub_frames > 1) {
      std::string why;
      if (!mm::cli::motion_blurred_frame(ctx, info, i, sub_frames, blurred, why)) {
        std::fprintf(stderr, "mmdec: %s: frame %u: %s\n", input.c_str(), i, why.c_str());
        mmdec_picture_unref(&pic);
        status = 1;
        break;
      }
    }
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const bool key = fi.kind == MMDEC_FRAME_NODE;
    auto frame_image = [&] {
      return mm::cli::box_downsample(sub_frames > 1 ? blurred : to_image(pic), downsample);
    };
    (key ? ms_keys : ms_between) += ms;
    ++(key ? n_keys : n_between);
    try {
      const std::string digest = (md5 || !verify_path.empty()) ? picture_md5(pic) : "";
      if (md5) std::fprintf(report, "%s  %u\n", digest.c_str(), i);
      if (!verify_path.empty()) {
        for (const auto& [frame, want] : expected.lines) {
          if (frame != i) continue;
          ++verified;
          if (want != digest) {
            std::fprintf(stderr, "mmdec: frame %u: MD5 %s, expected %s (%s)\n", i, digest.c_str(),
                         want.c_str(), verify_path.c_str());
            status = 1;
          }
        }
      }
      if (!out_dir.empty()) {
        char name[32];
        std::snprintf(name, sizeof name, "%06u.png", i);
        write_shown_png(fs::path(out_dir) / name, frame_image(), pic, backdrop);
      }
      if (y4m_file && !y4m.write_frame(frame_image())) {
        std::fprintf(stderr, "mmdec: %s: write error\n", y4m_path.c_str());
        status = 1;
      }
      if (originals) {
        const mm::input::FrameData truth = mm::input::load_frame(*originals, i);
        const mm::enc::Psnr p = mm::enc::psnr(frame_image(), truth.color);
        psnr_all.add(p);
        (key ? psnr_keys : psnr_between).add(p);
        per_frame.push_back({{"frame", i},
                             {"keyframe", key},
                             {"psnr", p.rgb},
                             {"psnr_r", p.r},
                             {"psnr_g", p.g},
                             {"psnr_b", p.b},
                             {"decode_ms", ms}});
        if (blurring) per_frame.back()["motion_blur_n"] = sub_frames;
        if (motion_blur == 0) per_frame.back()["largest_offset_px"] = largest_offset;
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mmdec: %s\n", e.what());
      status = 1;
    }
    mmdec_picture_unref(&pic);
    bar.update(int(i - first + 1), int(last - first + 1));
  }
  if (y4m_file && y4m_file != stdout) {
    const bool ok = std::fclose(y4m_file) == 0 && status == 0;
    std::error_code ec;
    if (ok) fs::rename(y4m_tmp, y4m_path, ec);
    if (!ok || ec) fs::remove(y4m_tmp, ec);
  }
  if (status == 0 && !verify_path.empty()) {
    if (verified == 0) {
      std::fprintf(stderr, "mmdec: %s lists none of the decoded frames\n", verify_path.c_str());
      status = 1;
    } else if (!quiet) {
      std::fprintf(report, "mmdec: %zu frames match %s\n", verified, verify_path.c_str());
    }
  }
  if (status == 0 && originals) {
    auto db = [](const mm::enc::PsnrAccumulator& a) { return a.frames() ? a.total().rgb : 0.0; };
    std::fprintf(report,
                 "mmdec: PSNR %.2f dB over %zu frames (keyframes %.2f dB x %zu, in-betweens %.2f dB x %zu)\n",
                 db(psnr_all), psnr_all.frames(), db(psnr_keys), psnr_keys.frames(), db(psnr_between),
                 psnr_between.frames());
    if (!json_path.empty()) {
      nlohmann::json doc = {{"stream", input},
                            {"psnr", db(psnr_all)},
                            {"psnr_keyframes", db(psnr_keys)},
                            {"psnr_inbetweens", db(psnr_between)},
                            {"mean_frame_psnr", psnr_all.mean_of_frame_psnr()},
                            {"frames", per_frame}};
      try {
        mm::io::write_text_file(json_path, doc.dump(2) + "\n");
      } catch (const std::exception& e) {
        std::fprintf(stderr, "mmdec: %s\n", e.what());
        status = 1;
      }
    }
  }
  if (status == 0 && !quiet && blurring && blur_frames)
    std::fprintf(report, "mmdec: motion blur: %zu views for %zu frames (N %d..%d per frame, mean %.2f)\n",
                 blur_views, blur_frames, motion_blur ? motion_blur : blur_min,
                 motion_blur ? motion_blur : blur_max, double(blur_views) / double(blur_frames));
  if (status == 0 && !quiet)
    std::fprintf(report, "mmdec: decoded %zu keyframes (%.2f ms each) and %zu in-betweens (%.2f ms each)\n",
                 n_keys, n_keys ? ms_keys / double(n_keys) : 0.0, n_between,
                 n_between ? ms_between / double(n_between) : 0.0);
  mmdec_close(&ctx);
  return status;
}
