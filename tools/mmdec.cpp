// mmdec: a morph-map stream in; PNG frames, YUV4MPEG2, per-frame MD5s or
// PSNR against the original renders out. Built only on the public C API.
// stdout carries only what was asked for (MD5 lines, the Y4M stream, the
// PSNR report); progress and summaries go to stderr.
#include "mmdec/mmdec.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli_util.h"
#include "common/downsample.h"
#include "common/mmdec_handle.h"
#include "common/motion_blur.h"
#include "common/y4m_writer.h"
#include "input/sequence_reader.h"
#include "io/image_io.h"
#include "mm/analysis/metrics.h"
#include "mm/analysis/stream_md5.h"
#include "mmdec_options.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using mm::cli::MmdecOptions;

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

// The open stream and what every mode needs of it.
struct Stream {
  std::vector<std::uint8_t> bytes;
  mm::cli::Decoder decoder;
  MmdecStreamInfo info{};
  std::optional<mm::RgbImage> background;
  std::uint32_t out_width = 0, out_height = 0;  // after --downsample

  MmdecContext* ctx() const { return decoder.get(); }
  const mm::RgbImage* backdrop() const { return background ? &*background : nullptr; }
};

// Reads and opens the stream. 0, or the exit status.
int open_stream(const MmdecOptions& o, Stream& s) {
  try {
    s.bytes = mm::io::read_binary_file(o.input);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmdec: %s\n", e.what());
    return 1;
  }
  MmdecSettings settings;
  mmdec_default_settings(&settings);
  settings.n_threads = o.threads;
  settings.output_alpha = o.blurring() ? 0 : 1;  // a sprite's pictures with alpha (blurred frames are RGB)
  if (const int r = s.decoder.open(s.bytes.data(), s.bytes.size(), settings); r < 0) {
    std::fprintf(stderr, "mmdec: %s: %s\n", o.input.c_str(), s.decoder.error(r));
    return 1;
  }
  mmdec_get_info(s.ctx(), &s.info);
  s.out_width = s.info.width / std::uint32_t(o.downsample);
  s.out_height = s.info.height / std::uint32_t(o.downsample);
  return 0;
}

// --background: read, and only for a sprite shown as decoded. 0, or the exit status.
int load_background(const MmdecOptions& o, Stream& s) {
  if (o.background_path.empty()) return 0;
  try {
    s.background = mm::io::read_rgb8(o.background_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmdec: %s\n", e.what());
    return 1;
  }
  if (!s.info.has_alpha || o.downsample > 1 || o.blurring() ||
      std::uint32_t(s.background->width) != s.info.width ||
      std::uint32_t(s.background->height) != s.info.height) {
    std::fprintf(stderr,
                 "mmdec: --background needs a stream with alpha, a %ux%u image, and no --downsample or "
                 "--motion-blur\n",
                 s.info.width, s.info.height);
    return 2;
  }
  return 0;
}

// Options that contradict each other or the stream. 0, or the exit status.
int check_filters(const MmdecOptions& o, const Stream& s) {
  if ((o.downsample > 1 || o.blurring()) && o.hashing()) {
    std::fprintf(
        stderr, "mmdec: --md5 and --verify hash the decoded pictures; drop --downsample and --motion-blur\n");
    return 2;
  }
  if (o.downsample > 1 &&
      (s.info.width % std::uint32_t(o.downsample) || s.info.height % std::uint32_t(o.downsample))) {
    std::fprintf(stderr, "mmdec: --downsample %d does not divide %s's frame size %ux%u\n", o.downsample,
                 o.input.c_str(), s.info.width, s.info.height);
    return 2;
  }
  return 0;
}

// --t: one view of --face, its MD5 (--md5) and its PNG (-o).
int write_view(const MmdecOptions& o, const Stream& s) {
  if (!(*o.view_t >= 0.0 && *o.view_t <= 1.0)) {
    std::fprintf(stderr, "mmdec: --t %g is outside [0, 1]\n", *o.view_t);
    return 2;
  }
  mm::cli::Picture pic;
  const std::uint32_t t = std::uint32_t(std::lround(*o.view_t * 65536.0));
  if (pic.synthesize(s.ctx(), o.view_face, t) < 0) {
    std::fprintf(stderr, "mmdec: %s: %s\n", o.input.c_str(), mmdec_last_error(s.ctx()));
    return 1;
  }
  if (o.md5) std::printf("%s  face%u@%u\n", mm::analysis::picture_md5(*pic).c_str(), o.view_face, t);
  try {
    if (!o.out_dir.empty())
      write_shown_png(o.out_dir, mm::cli::box_downsample(to_image(*pic), o.downsample), *pic, s.backdrop());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmdec: %s\n", e.what());
    return 1;
  }
  return 0;
}

// --camera: the view of every camera of a transforms.json-style file, as
// DIR/view_NNNNN.png (-o DIR) and MD5s (--md5), with where each was placed.
int write_camera_views(const MmdecOptions& o, const Stream& s) {
  mm::input::SequenceInfo cams;
  try {
    cams = mm::input::read_cameras(o.camera_json);
  } catch (const mm::input::InputError& e) {
    std::fprintf(stderr, "mmdec: %s\n", e.what());
    return 2;
  }
  if (cams.width != int(s.info.width) || cams.height != int(s.info.height)) {
    std::fprintf(stderr, "mmdec: %s: the cameras are for %dx%d images, the stream %s is %ux%u\n",
                 o.camera_json.c_str(), cams.width, cams.height, o.input.c_str(), s.info.width,
                 s.info.height);
    return 2;
  }
  try {
    if (!o.out_dir.empty()) fs::create_directories(o.out_dir);
    for (std::size_t i = 0; i < cams.frames.size(); ++i) {
      const mm::Camera& c = cams.frames[i].camera;
      MmdecCamera camera{c.k.fx, c.k.fy, c.k.cx, c.k.cy, {}};
      for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 4; ++col) camera.cam_to_world[4 * r + col] = c.cam_to_world[col][r];
      mm::cli::Picture pic;
      MmdecViewPlace place{};
      if (pic.synthesize_camera(s.ctx(), camera, &place) < 0) {
        std::fprintf(stderr, "mmdec: %s: camera %zu: %s\n", o.camera_json.c_str(), i,
                     mmdec_last_error(s.ctx()));
        return 1;
      }
      const std::string name = "view_" +
                               std::string(5 - std::min<std::size_t>(5, std::to_string(i).size()), '0') +
                               std::to_string(i) + ".png";
      if (o.md5) std::printf("%s  %s\n", mm::analysis::picture_md5(*pic).c_str(), name.c_str());
      if (!o.quiet)
        std::fprintf(stderr, "mmdec: camera %zu: face %u at t %.4f, t2 %.4f, %.3g from it\n", i,
                     place.face_id, place.t / 65536.0, place.t2 / 65536.0, place.distance);
      if (!o.out_dir.empty())
        write_shown_png(fs::path(o.out_dir) / name, mm::cli::box_downsample(to_image(*pic), o.downsample),
                        *pic, s.backdrop());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmdec: %s\n", e.what());
    return 1;
  }
  return 0;
}

// Everything the frame loop writes to or adds up.
struct Outputs {
  std::FILE* report = stdout;  // stderr when stdout carries the Y4M stream
  Md5Expectation expected;     // --verify
  std::size_t verified = 0;
  std::optional<mm::input::SequenceInfo> originals;  // --psnr
  std::FILE* y4m_file = nullptr;
  std::string y4m_tmp;  // written, then renamed to the --y4m path when all went well
  std::optional<mm::cli::Y4mWriter> y4m;
  mm::analysis::PsnrAccumulator psnr_all, psnr_keys, psnr_between;
  nlohmann::json per_frame = nlohmann::json::array();
  double ms_keys = 0, ms_between = 0;
  std::size_t n_keys = 0, n_between = 0;
  std::size_t blur_views = 0, blur_frames = 0;
  int blur_min = 0, blur_max = 0;
};

// --verify's file and --psnr's originals (which must match the stream).
// 0, or the exit status.
int open_references(const MmdecOptions& o, const Stream& s, Outputs& out) {
  if (!o.verify_path.empty()) {
    std::string error;
    if (!read_md5_file(o.verify_path, out.expected, error)) {
      std::fprintf(stderr, "mmdec: %s\n", error.c_str());
      return 2;
    }
  }
  try {
    if (!o.psnr_json.empty()) {
      out.originals = mm::input::read_sequence(o.psnr_json);
      if (out.originals->frames.size() != s.info.frame_count ||
          std::uint32_t(out.originals->width) != s.out_width ||
          std::uint32_t(out.originals->height) != s.out_height) {
        std::fprintf(stderr, "mmdec: %s does not describe this stream's %u frames of %ux%u\n",
                     o.psnr_json.c_str(), s.info.frame_count, s.out_width, s.out_height);
        return 2;
      }
    }
    if (!o.out_dir.empty()) fs::create_directories(o.out_dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmdec: %s\n", e.what());
    return 1;
  }
  return 0;
}

// --y4m: stdout, or FILE.part until the last frame is written. 0, or the exit status.
int open_y4m(const MmdecOptions& o, const Stream& s, Outputs& out) {
  if (!o.y4m_path.empty()) {
    if (o.y4m_path == "-") {
      out.y4m_file = stdout;
    } else {
      out.y4m_tmp = o.y4m_path + ".part";
      out.y4m_file = std::fopen(out.y4m_tmp.c_str(), "wb");
      if (!out.y4m_file) {
        std::fprintf(stderr, "mmdec: %s: cannot create\n", out.y4m_tmp.c_str());
        return 1;
      }
    }
  }
  out.y4m.emplace(out.y4m_file, int(s.out_width), int(s.out_height), int(s.info.frame_rate_num),
                  int(s.info.frame_rate_den));
  // stdout carries the Y4M stream when asked to, so reports go to stderr then.
  out.report = out.y4m_file == stdout ? stderr : stdout;
  return 0;
}

// The Y4M file closed, and renamed into place only if everything succeeded.
void close_y4m(const MmdecOptions& o, Outputs& out, int status) {
  if (!out.y4m_file || out.y4m_file == stdout) return;
  const bool ok = std::fclose(out.y4m_file) == 0 && status == 0;
  std::error_code ec;
  if (ok) fs::rename(out.y4m_tmp, o.y4m_path, ec);
  if (!ok || ec) fs::remove(out.y4m_tmp, ec);
}

// One coded frame: the decoded picture, and its motion-blurred version
// when --motion-blur asks for more than one instant.
struct Frame {
  mm::cli::Picture pic;
  mm::RgbImage blurred;
  int sub_frames = 1;
  double largest_offset = 0;  // --motion-blur auto's D
  double ms = 0;
  bool key = false;
};

// Decodes frame `i` (and blurs it). 0, or the exit status.
int decode_frame(const MmdecOptions& o, const Stream& s, std::uint32_t i, Frame& f, Outputs& out) {
  MmdecFrameInfo fi;
  mmdec_get_frame_info(s.ctx(), i, &fi);
  f.key = fi.kind == MMDEC_FRAME_NODE;
  const auto t0 = Clock::now();
  if (f.pic.decode(s.ctx(), i) < 0) {
    std::fprintf(stderr, "mmdec: %s: frame %u: %s\n", o.input.c_str(), i, mmdec_last_error(s.ctx()));
    return 1;
  }
  f.sub_frames = o.motion_blur;
  if (o.motion_blur == 0) {
    f.sub_frames = mm::cli::adaptive_sub_frames(s.ctx(), s.info, i, o.blur_rule, &f.largest_offset);
    out.blur_min = out.blur_frames ? std::min(out.blur_min, f.sub_frames) : f.sub_frames;
    out.blur_max = std::max(out.blur_max, f.sub_frames);
  }
  if (o.blurring()) {
    out.blur_views += std::size_t(f.sub_frames);
    ++out.blur_frames;
  }
  if (f.sub_frames > 1) {
    std::string why;
    if (!mm::cli::motion_blurred_frame(s.ctx(), s.info, i, f.sub_frames, f.blurred, why)) {
      std::fprintf(stderr, "mmdec: %s: frame %u: %s\n", o.input.c_str(), i, why.c_str());
      return 1;
    }
  }
  f.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  (f.key ? out.ms_keys : out.ms_between) += f.ms;
  ++(f.key ? out.n_keys : out.n_between);
  return 0;
}

// --md5 and --verify for frame `i`. 0, or 1 on a mismatch.
int hash_frame(const MmdecOptions& o, std::uint32_t i, const Frame& f, Outputs& out) {
  const std::string digest = mm::analysis::picture_md5(*f.pic);
  if (o.md5) std::fputs(mm::analysis::md5_line(digest, i).c_str(), out.report);
  int status = 0;
  for (const auto& [frame, want] : out.expected.lines) {
    if (frame != i) continue;
    ++out.verified;
    if (want != digest) {
      std::fprintf(stderr, "mmdec: frame %u: MD5 %s, expected %s (%s)\n", i, digest.c_str(), want.c_str(),
                   o.verify_path.c_str());
      status = 1;
    }
  }
  return status;
}

// --psnr for frame `i`, shown as `image`.
void measure_frame(const MmdecOptions& o, std::uint32_t i, const Frame& f, const mm::RgbImage& image,
                   Outputs& out) {
  const mm::input::FrameData truth = mm::input::load_frame(*out.originals, i);
  const mm::analysis::Psnr p = mm::analysis::psnr(image, truth.color);
  out.psnr_all.add(p);
  (f.key ? out.psnr_keys : out.psnr_between).add(p);
  out.per_frame.push_back({{"frame", i},
                           {"keyframe", f.key},
                           {"psnr", p.rgb},
                           {"psnr_r", p.r},
                           {"psnr_g", p.g},
                           {"psnr_b", p.b},
                           {"decode_ms", f.ms}});
  if (o.blurring()) out.per_frame.back()["motion_blur_n"] = f.sub_frames;
  if (o.motion_blur == 0) out.per_frame.back()["largest_offset_px"] = f.largest_offset;
}

// Everything asked of frame `i`: MD5s, PNG, Y4M, PSNR. 0, or the exit status.
int emit_frame(const MmdecOptions& o, const Stream& s, std::uint32_t i, const Frame& f, Outputs& out) {
  int status = 0;
  try {
    if (o.hashing()) status = hash_frame(o, i, f, out);
    const bool shown = !o.out_dir.empty() || out.y4m_file || out.originals;
    // What the frame is shown as: decoded (or blurred), then filtered when asked.
    const mm::RgbImage image =
        shown ? mm::cli::box_downsample(f.sub_frames > 1 ? f.blurred : to_image(*f.pic), o.downsample)
              : mm::RgbImage();
    if (!o.out_dir.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "%06u.png", i);
      write_shown_png(fs::path(o.out_dir) / name, image, *f.pic, s.backdrop());
    }
    if (out.y4m_file && !out.y4m->write_frame(image)) {
      std::fprintf(stderr, "mmdec: %s: write error\n", o.y4m_path.c_str());
      status = 1;
    }
    if (out.originals) measure_frame(o, i, f, image, out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmdec: %s\n", e.what());
    status = 1;
  }
  return status;
}

// The end of --verify: some frame must have been checked. 0, or 1.
int report_verify(const MmdecOptions& o, const Outputs& out) {
  if (o.verify_path.empty()) return 0;
  if (out.verified == 0) {
    std::fprintf(stderr, "mmdec: %s lists none of the decoded frames\n", o.verify_path.c_str());
    return 1;
  }
  if (!o.quiet) std::fprintf(stderr, "mmdec: %zu frames match %s\n", out.verified, o.verify_path.c_str());
  return 0;
}

// The motion blur's views per frame: part of the PSNR report (the figures
// it was measured with) when there is one, a summary on stderr otherwise.
void report_blur(const MmdecOptions& o, const Outputs& out) {
  if (o.quiet || !o.blurring() || !out.blur_frames) return;
  std::fprintf(out.originals ? out.report : stderr,
               "mmdec: motion blur: %zu views for %zu frames (N %d..%d per frame, mean %.2f)\n",
               out.blur_views, out.blur_frames, o.motion_blur ? o.motion_blur : out.blur_min,
               o.motion_blur ? o.motion_blur : out.blur_max,
               double(out.blur_views) / double(out.blur_frames));
}

// --psnr's report (stdout, unless the Y4M stream is there) and --json. 0, or 1.
int report_psnr(const MmdecOptions& o, const Outputs& out) {
  if (!out.originals) return 0;
  auto db = [](const mm::analysis::PsnrAccumulator& a) { return a.frames() ? a.total().rgb : 0.0; };
  std::fprintf(out.report,
               "mmdec: PSNR %.2f dB over %zu frames (keyframes %.2f dB x %zu, in-betweens %.2f dB x %zu)\n",
               db(out.psnr_all), out.psnr_all.frames(), db(out.psnr_keys), out.psnr_keys.frames(),
               db(out.psnr_between), out.psnr_between.frames());
  std::vector<std::pair<std::uint32_t, double>> by_frame;
  for (const nlohmann::json& f : out.per_frame)
    by_frame.emplace_back(f["frame"].get<std::uint32_t>(), f["psnr"].get<double>());
  std::sort(by_frame.begin(), by_frame.end());
  std::vector<double> psnr;
  for (const auto& [frame, db_value] : by_frame) psnr.push_back(db_value);
  const mm::analysis::QualitySteadiness steady = mm::analysis::quality_steadiness(psnr);
  const std::uint32_t swing_frame = by_frame.empty() ? 0 : by_frame[steady.swing_frame].first;
  std::fprintf(out.report,
               "mmdec: steadiness: frames within %.2f dB of their mean %.2f dB (worst %.2f dB below); "
               "largest swing %.2f dB, frame %u against its neighbours\n",
               steady.largest_from, steady.mean, steady.worst_below, steady.swing, swing_frame);
  if (o.json_path.empty()) return 0;
  const nlohmann::json doc = {{"stream", o.input},
                              {"psnr", db(out.psnr_all)},
                              {"psnr_keyframes", db(out.psnr_keys)},
                              {"psnr_inbetweens", db(out.psnr_between)},
                              {"mean_frame_psnr", out.psnr_all.mean_of_frame_psnr()},
                              {"steadiness",
                               {{"largest_from_mean_db", steady.largest_from},
                                {"worst_below_mean_db", steady.worst_below},
                                {"swing_db", steady.swing},
                                {"swing_frame", swing_frame}}},
                              {"frames", out.per_frame}};
  try {
    mm::io::write_text_file(o.json_path, doc.dump(2) + "\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmdec: %s\n", e.what());
    return 1;
  }
  return 0;
}

// The summaries after a successful run, on stderr.
int report(const MmdecOptions& o, const Outputs& out) {
  int status = report_verify(o, out);
  if (status == 0) status = report_psnr(o, out);
  if (status != 0) return status;
  report_blur(o, out);
  if (!o.quiet)
    std::fprintf(stderr, "mmdec: decoded %zu keyframes (%.2f ms each) and %zu in-betweens (%.2f ms each)\n",
                 out.n_keys, out.n_keys ? out.ms_keys / double(out.n_keys) : 0.0, out.n_between,
                 out.n_between ? out.ms_between / double(out.n_between) : 0.0);
  return 0;
}

// The coded frames of --frames (all by default) through every output asked for.
int decode_frames(const MmdecOptions& o, const Stream& s) {
  std::uint32_t first = 0, last = s.info.frame_count - 1;
  if (!o.frames_text.empty()) {
    const auto range = mm::cli::parse_range(o.frames_text, s.info.frame_count);
    if (!range) {
      std::fprintf(stderr, "mmdec: --frames '%s' is not a range inside 0:%u\n", o.frames_text.c_str(),
                   s.info.frame_count - 1);
      return 2;
    }
    std::tie(first, last) = *range;
  }
  Outputs out;
  if (const int r = open_references(o, s, out); r != 0) return r;
  if (const int r = open_y4m(o, s, out); r != 0) return r;
  mm::cli::Progress bar("mmdec", !o.quiet && isatty(STDERR_FILENO) != 0 && !o.md5);
  int status = 0;
  for (std::uint32_t i = first; i <= last && status == 0; ++i) {
    Frame f;
    status = decode_frame(o, s, i, f, out);
    if (status != 0) break;
    status = emit_frame(o, s, i, f, out);
    bar.update(int(i - first + 1), int(last - first + 1));
  }
  close_y4m(o, out, status);
  return status == 0 ? report(o, out) : status;
}

int run(const MmdecOptions& o) {
  Stream s;
  if (const int r = open_stream(o, s); r != 0) return r;
  if (const int r = load_background(o, s); r != 0) return r;
  if (const int r = check_filters(o, s); r != 0) return r;
  if (!o.camera_json.empty()) return write_camera_views(o, s);
  return o.view_t ? write_view(o, s) : decode_frames(o, s);
}

}  // namespace

int main(int argc, char** argv) {
  MmdecOptions options;
  if (const auto exit_status = mm::cli::parse_mmdec_options(argc, argv, options)) return *exit_status;
  return run(options);
}
