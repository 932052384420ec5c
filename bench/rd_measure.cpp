// How mm_rd_bench makes and measures its points. Every codec's output ends
// up as RGB frames compared with the original renders by one function
// (sequence_psnr): our decoder's PNGs, and the peers' streams decoded by
// ffmpeg to rgb24; no codec is measured by its own tools alone.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "rd_bench.h"

namespace mm::bench {
namespace {

namespace fs = std::filesystem;

// ffmpeg's YUV -> RGB conversion for measuring: with its default flags an
// rgb24 output takes a fast path that does not interpolate chroma and costs
// the peers ~0.9 dB on these scenes; these flags give the interpolated
// conversion ffmpeg uses for planar RGB, so the peers are measured at their best.
constexpr const char* kMeasureSwsFlags = "-sws_flags bicubic+accurate_rnd+full_chroma_int";

nlohmann::json read_json(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
}

bool render_matches(const Scene& s) {
  if (!fs::exists(s.transforms)) return false;
  try {
    const nlohmann::json doc = read_json(s.transforms);
    const nlohmann::json& meta = doc.at("mm_scene");
    return meta.at("path") == s.path && meta.value("supersample", 1) == s.supersample &&
           !meta.value("sky", false) && doc.at("w") == s.width && doc.at("h") == s.height &&
           doc.at("frames").size() == std::size_t(s.frames);
  } catch (const std::exception&) {
    return false;
  }
}

std::string escape_percent(const std::string& s) {
  std::string out;
  for (const char c : s) out += c == '%' ? std::string("%%") : std::string(1, c);
  return out;
}

// ffmpeg reads numbered images through a printf pattern. The frame names of
// transforms.json must be one directory, one prefix and suffix, and
// consecutive numbers of one width: "images/frame_%05d.png" from 0 (or S).
std::string image2_input(const std::vector<fs::path>& images, double fps) {
  const fs::path& first = images.front();
  const std::string name = first.filename().string();
  const std::size_t end = name.find_last_of("0123456789");
  if (end == std::string::npos) throw std::runtime_error(first.string() + ": no frame number in the name");
  std::size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1]))) --begin;
  const std::string prefix = name.substr(0, begin), suffix = name.substr(end + 1);
  const int digits = int(end + 1 - begin);
  const long start = std::stol(name.substr(begin, std::size_t(digits)));
  for (std::size_t i = 0; i < images.size(); ++i) {
    char number[32];
    std::snprintf(number, sizeof number, "%0*ld", digits, start + long(i));
    if (images[i] != first.parent_path() / (prefix + number + suffix))
      throw std::runtime_error(images[i].string() + ": frame names do not follow " + prefix + "%0" +
                               std::to_string(digits) + "d" + suffix + " from " + std::to_string(start));
  }
  const fs::path pattern = first.parent_path() / (escape_percent(prefix) + "%0" + std::to_string(digits) +
                                                  "d" + escape_percent(suffix));
  return "-framerate " + general(fps) + " -start_number " + std::to_string(start) + " -i " +
         quote(pattern.string());
}

// 8-bit RGB only: 16-bit or alpha would be converted differently by ffmpeg.
std::vector<RgbImage> read_images(const std::vector<fs::path>& files) {
  std::vector<RgbImage> frames;
  for (const fs::path& file : files) {
    const cv::Mat bgr = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    if (bgr.empty()) throw std::runtime_error(file.string() + ": cannot read the image");
    if (bgr.type() != CV_8UC3)
      throw std::runtime_error(file.string() + ": not 8-bit RGB (OpenCV type " + std::to_string(bgr.type()) +
                               ")");
    RgbImage& img = frames.emplace_back(bgr.cols, bgr.rows);
    cv::cvtColor(bgr, cv::Mat(bgr.rows, bgr.cols, CV_8UC3, img.pixels.data()), cv::COLOR_BGR2RGB);
  }
  return frames;
}

// Rate from the stream file's size, whole file included (for ours: every
// chunk, index and checksum of the .mmv; for the peers: the raw bitstream,
// plus the IVF file and frame headers for aom, 32 + 12 bytes per frame).
void set_rate(RdPoint& p, const fs::path& stream, const Scene& s) {
  p.bytes = fs::file_size(stream);
  const double bits = double(p.bytes) * 8, frames = double(s.reference.size());
  p.kbps = bits / frames * s.fps / 1000;
  p.bpp = bits / (frames * double(s.width) * double(s.height));
}

void remove_unless_kept(const Job& job, const fs::path& p) {
  if (!job.keep) fs::remove_all(p);
}

std::string ffmpeg(const Job& job) {
  return quote(job.tools.ffmpeg) + " -nostdin -hide_banner -loglevel error -y ";
}

// Decodes `stream` to raw rgb24, every decoded frame once (no frames dropped
// or repeated). The matrix is ffmpeg's default for the stream's tags; the
// peers' YCbCr streams are untagged, so it is BT.601 limited range, the same
// matrix ffmpeg used to make their YUV from the PNGs. Their gbrp streams are
// tagged RGB (identity matrix) and decode to gbrp: no matrix at all.
std::vector<RgbImage> decode_to_rgb24(const Job& job, const fs::path& stream, const fs::path& out) {
  run(ffmpeg(job) + "-i " + quote(stream) + " -fps_mode passthrough " + kMeasureSwsFlags +
      " -f rawvideo -pix_fmt rgb24 " + quote(out));
  auto frames = read_raw(out, job.scene.width, job.scene.height, job.scene.reference.size());
  remove_unless_kept(job, out);
  return frames;
}

// ffmpeg's psnr filter with both inputs as planar RGB (gbrp), so its
// "average" (10 log10(255^2 / MSE), the MSE averaged over frames and planes)
// is the same definition as sequence_psnr, computed after ffmpeg's own
// conversion. `test_filter` comes before it; frames pair by index (setpts=N).
double ffmpeg_psnr(const Job& job, const std::string& test_input, const std::string& test_filter) {
  const std::string pair = "settb=1/1000,setpts=N";
  const std::string graph = "[0:v]" + pair + (test_filter.empty() ? "" : "," + test_filter) +
                            ",format=gbrp[test];[1:v]" + pair + ",format=gbrp[ref];[test][ref]psnr";
  const std::string command = quote(job.tools.ffmpeg) + " -nostdin -hide_banner -loglevel info " +
                              test_input + " " + job.scene.ffmpeg_input + " -lavfi " + quote(graph) +
                              " -f null - 2>&1";
  const std::string output = capture(command);
  // The summary line: "[Parsed_psnr_6 @ 0x...] PSNR r:.. g:.. b:.. average:30.25 min:.. max:..".
  const std::size_t line = output.rfind("PSNR r:");
  const std::size_t key = line == std::string::npos ? line : output.find("average:", line);
  if (key == std::string::npos)
    throw std::runtime_error("no 'PSNR ... average:' in the output of: " + command + "\n" + output);
  const std::string value = output.substr(key + 8, output.find_first_of(" \n", key) - key - 8);
  try {
    return value == "inf" ? INFINITY : std::stod(value);
  } catch (const std::exception&) {
    throw std::runtime_error("cannot parse psnr average '" + value + "' from: " + command);
  }
}

// The pixel format ffmpeg's decoder gives for `stream`, from the input
// stream's line "Video: CODEC (...), FMT(...)" ("" when it is not found).
std::string decoded_pix_fmt(const Job& job, const fs::path& stream) {
  const std::string output = capture(quote(job.tools.ffmpeg) + " -nostdin -hide_banner -loglevel info -i " +
                                     quote(stream) + " -frames:v 1 -f null - 2>&1");
  const std::size_t video = output.find("Video: ");
  if (video == std::string::npos) return "";
  const std::string line = output.substr(video, output.find('\n', video) - video);
  for (const char* format : {"yuv420p", "yuv444p", "gbrp"}) {
    const std::string f = format;
    if (line.find(", " + f + "(") != std::string::npos || line.find(", " + f + ",") != std::string::npos)
      return f;
  }
  return line;
}

// The reference frames (`images`, s.width x s.height) and ffmpeg's reader of them.
void load_frames(Scene& s, const std::vector<fs::path>& images) {
  s.ffmpeg_input = image2_input(images, s.fps);
  s.reference = read_images(images);
  for (std::size_t i = 0; i < images.size(); ++i)
    if (s.reference[i].width != s.width || s.reference[i].height != s.height)
      throw std::runtime_error(images[i].string() + ": not " + std::to_string(s.width) + "x" +
                               std::to_string(s.height));
}

}  // namespace

void prepare_scene(const std::string& mmscene, Scene& s, bool reuse) {
  s.transforms = s.dir + "/transforms.json";
  if (reuse && render_matches(s)) {
    std::fprintf(stderr, "[%s] reusing the render in %s\n", s.path.c_str(), s.dir.c_str());
  } else {
    std::fprintf(stderr, "[%s] rendering %d frames at %dx%d, supersample %d\n", s.path.c_str(), s.frames,
                 s.width, s.height, s.supersample);
    const double seconds =
        run(quote(mmscene) + " --path " + quote(s.path) + " --frames " + std::to_string(s.frames) +
            " --size " + std::to_string(s.width) + "x" + std::to_string(s.height) + " --supersample " +
            std::to_string(s.supersample) + " -o " + quote(s.dir));
    std::fprintf(stderr, "[%s] rendered in %.1f s\n", s.path.c_str(), seconds);
  }
  std::vector<fs::path> images;
  const nlohmann::json doc = read_json(s.transforms);
  for (const nlohmann::json& frame : doc.at("frames"))
    images.push_back(fs::path(s.dir) / frame.at("file_path").get<std::string>());
  if (images.size() != std::size_t(s.frames))
    throw std::runtime_error(s.transforms + ": " + std::to_string(images.size()) + " frames, asked for " +
                             std::to_string(s.frames));
  load_frames(s, images);
}

void prepare_scene_dir(Scene& s, const std::string& work) {
  s.dir = s.source;
  const std::string given = s.source + "/transforms.json";
  nlohmann::json doc = read_json(given);
  if (!doc.contains("frames") || !doc.at("frames").is_array() || doc.at("frames").empty())
    throw std::runtime_error(given + ": no frames");
  const nlohmann::json& all = doc.at("frames");
  // A frame's files as mmenc finds them (docs/input.md): relative to the
  // JSON's directory; a colour path without extension that names no file gets ".png".
  auto resolve = [&](const nlohmann::json& frame, const char* key, bool colour) {
    if (!frame.contains(key) || !frame.at(key).is_string())
      throw std::runtime_error(given + ": a frame without " + key);
    fs::path p(frame.at(key).get<std::string>());
    if (p.is_relative()) p = fs::path(s.source) / p;
    if (colour && !fs::exists(p) && p.extension().empty()) p += ".png";
    return fs::absolute(p).lexically_normal();
  };
  std::vector<fs::path> images, depths;
  for (const nlohmann::json& frame : all) {
    const fs::path image = resolve(frame, "file_path", true),
                   depth = resolve(frame, "depth_file_path", false);
    if (!fs::is_regular_file(image) || !fs::is_regular_file(depth)) break;
    images.push_back(image);
    depths.push_back(depth);
  }
  if (images.size() < 2)
    throw std::runtime_error(given + ": " + std::to_string(images.size()) +
                             " frames with both colour and depth files (at least 2 needed)");
  s.frames = int(images.size());
  if (images.size() == all.size()) {
    s.transforms = given;
  } else {
    std::fprintf(stderr, "[%s] %zu of the %zu frames of %s have their files; using frames 0..%zu\n",
                 s.path.c_str(), images.size(), all.size(), given.c_str(), images.size() - 1);
    nlohmann::json frames = nlohmann::json::array();
    for (std::size_t i = 0; i < images.size(); ++i) {
      nlohmann::json frame = all[i];
      frame["file_path"] = images[i].string();
      frame["depth_file_path"] = depths[i].string();
      frames.push_back(std::move(frame));
    }
    doc["frames"] = std::move(frames);
    fs::create_directories(work);
    s.transforms = work + "/transforms.json";
    std::ofstream out(s.transforms);
    out << doc.dump(1) << "\n";
    if (!out) throw std::runtime_error(s.transforms + ": cannot write");
  }
  const cv::Mat first = cv::imread(images.front().string(), cv::IMREAD_UNCHANGED);
  if (first.empty()) throw std::runtime_error(images.front().string() + ": cannot read the image");
  s.width = first.cols;
  s.height = first.rows;
  s.supersample = 0;  // not an mmscene render
  std::fprintf(stderr, "[%s] %d frames at %dx%d from %s\n", s.path.c_str(), s.frames, s.width, s.height,
               s.source.c_str());
  load_frames(s, images);
}

std::vector<OursSetting> ours_ladder() {
  // Explored at 640x360: quality 5..95 moves the keyframes from ~25 to
  // ~47 dB, but the in-betweens (most frames) saturate (slide ~31.4 dB, orbit
  // ~27.6, dolly and pan ~28.3 on aliased renders) where interpolation, not
  // keyframe quality, limits them, so the top points mostly show that
  // ceiling. Denser keyframes (--keyint 4 or 8) were no better at equal rate;
  // a larger --threshold saves little map rate for its PSNR loss. Targets
  // above what a path allows fall back to mmenc's --psnr-drop rule.
  return {{5, 24}, {20, 26}, {35, 28}, {50, 30}, {65, 32}, {80, 34}, {95, 36}};
}

std::vector<Peer> all_peers(const std::string& pix_fmt) {
  const std::vector<int> x26x = {15, 21, 27, 33, 39, 45, 51};
  const bool rgb = pix_fmt == "gbrp";
  return {
      {"x265", "-c:v libx265 -preset medium -x265-params log-level=error", x26x, "hevc", "265", pix_fmt},
      {"x264", rgb ? "-c:v libx264rgb -preset medium" : "-c:v libx264 -preset medium", x26x, "h264", "264",
       rgb ? "rgb24" : pix_fmt},
      {"aom",
       "-c:v libaom-av1 -cpu-used 6 -row-mt 1 -threads 2 -b:v 0",
       {15, 23, 31, 39, 47, 55, 63},
       "ivf",
       "ivf",
       pix_fmt},
  };
}

RdPoint measure_ours(const Job& job, const OursSetting& setting, const std::string& work) {
  fs::create_directories(work);
  const std::string tag = "q" + std::to_string(setting.quality) + "_t" + general(setting.psnr_target);
  const std::string base = work + "/" + tag, stream = base + ".mmv", stats = base + ".stats.json";
  const std::string psnr_json = base + ".psnr.json", y4m = base + ".y4m", frames_dir = base + "_frames";
  RdPoint p;
  p.codec = "ours";
  p.setting = "q" + std::to_string(setting.quality) + " t" + general(setting.psnr_target);
  p.encode_seconds = run(quote(job.tools.mmenc) + " " + quote(job.scene.transforms) + " -o " + quote(stream) +
                         " --stats " + quote(stats) + " -q --quality " + std::to_string(setting.quality) +
                         " --psnr-target " + general(setting.psnr_target));
  fs::remove_all(frames_dir);  // no stale frames from an earlier run can be measured
  run(quote(job.tools.mmdec) + " " + quote(stream) + " -q -o " + quote(frames_dir) + " --y4m " + quote(y4m) +
      " --psnr " + quote(job.scene.transforms) + " --json " + quote(psnr_json));
  set_rate(p, stream, job.scene);
  std::vector<fs::path> files;
  for (std::size_t i = 0; i < job.scene.reference.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.png", i);
    files.push_back(fs::path(frames_dir) / name);
  }
  p.psnr = sequence_psnr(read_images(files), job.scene.reference);
  p.psnr_mmdec = read_json(psnr_json).at("psnr").get<double>();
  // mmdec's Y4M is 4:4:4 BT.709 limited range, which ffmpeg cannot tell from
  // the file (it would assume BT.601): say so before it converts to RGB.
  p.psnr_ffmpeg = ffmpeg_psnr(job, "-i " + quote(y4m), "scale=in_color_matrix=bt709:in_range=tv");
  p.note = std::to_string(read_json(stats).value("keyframes", 0)) + " keys";
  remove_unless_kept(job, frames_dir);
  remove_unless_kept(job, y4m);
  return p;
}

RdPoint measure_peer(const Job& job, const Peer& peer, int crf, const std::string& work) {
  fs::create_directories(work);
  const std::string base = work + "/" + peer.name + "_crf" + std::to_string(crf);
  const std::string stream = base + "." + peer.extension;
  RdPoint p;
  p.codec = peer.name;
  p.setting = "crf" + std::to_string(crf);
  p.encode_seconds =
      run(ffmpeg(job) + job.scene.ffmpeg_input + " -pix_fmt " + peer.pix_fmt + " " + peer.options + " -crf " +
          std::to_string(crf) + " -f " + peer.muxer + " " + quote(stream));
  set_rate(p, stream, job.scene);
  // The stream must decode to the format it was made from (for gbrp: planar
  // RGB, which reaches rgb24 by rearranging bytes; no YCbCr on the way).
  const std::string decoded = decoded_pix_fmt(job, stream);
  if (decoded != job.pix_fmt)
    throw std::runtime_error(stream + ": ffmpeg decodes it as '" + decoded + "', not " + job.pix_fmt);
  p.psnr = sequence_psnr(decode_to_rgb24(job, stream, base + ".rgb"), job.scene.reference);
  p.psnr_ffmpeg = ffmpeg_psnr(job, "-i " + quote(stream), "");
  return p;
}

double format_ceiling(const Job& job, const std::string& work) {
  fs::create_directories(work);
  const Scene& s = job.scene;
  const std::string as_read = work + "/ffmpeg_png_read.rgb";
  run(ffmpeg(job) + s.ffmpeg_input + " -f rawvideo -pix_fmt rgb24 " + quote(as_read));
  const double same = sequence_psnr(read_raw(as_read, s.width, s.height, s.reference.size()), s.reference);
  remove_unless_kept(job, as_read);
  if (!std::isinf(same))
    throw std::runtime_error("ffmpeg reads " + s.dir + "'s PNGs differently from cv::imread (PSNR " +
                             general(same) + " dB)");
  // As the encoders get it (default conversion flags), then back as measured.
  const std::string yuv = work + "/" + job.pix_fmt + ".yuv",
                    back = work + "/" + job.pix_fmt + "_round_trip.rgb";
  run(ffmpeg(job) + s.ffmpeg_input + " -pix_fmt " + job.pix_fmt + " -f rawvideo " + quote(yuv));
  run(ffmpeg(job) + "-f rawvideo -pix_fmt " + job.pix_fmt + " -s " + std::to_string(s.width) + "x" +
      std::to_string(s.height) + " -i " + quote(yuv) + " " + kMeasureSwsFlags +
      " -f rawvideo -pix_fmt rgb24 " + quote(back));
  const double ceiling = sequence_psnr(read_raw(back, s.width, s.height, s.reference.size()), s.reference);
  remove_unless_kept(job, yuv);
  remove_unless_kept(job, back);
  return ceiling;
}

}  // namespace mm::bench
