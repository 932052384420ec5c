// mm_rd_bench: rate-distortion of our codec against x265, x264 and libaom-av1
// on mmscene camera paths. Each path is rendered once; every codec encodes the
// same PNGs at several quality settings, every stream is decoded back to RGB
// and measured by one function (rd::sequence_psnr) against those PNGs, and our
// codec's BD-rate against each peer is printed per path. A benchmark, not a
// test: it prints figures and fails only when a command fails.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "bd_rate.h"
#include "rd_codecs.h"
#include "rd_plot.h"
#include "rd_point.h"
#include "rd_report.h"
#include "rd_scene.h"
#include "rd_shell.h"

namespace {

namespace fs = std::filesystem;
constexpr double kFps = 30;  // mmenc's default --fps; the peers get the same -framerate

struct Options {
  fs::path out = "rd-bench";
  std::vector<std::string> paths = {"slide", "orbit", "dolly", "pan"};
  std::string size = "640x360";
  int frames = 96;
  int supersample = 1;
  int points = 0;
  std::string pix_fmt = "yuv420p";
  std::vector<std::string> peers = {"x265", "x264", "aom"};
  bool keep = false;
  fs::path csv, bin;
  std::string ffmpeg = "ffmpeg";
};

void parse_size(const std::string& text, int& w, int& h) {
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 || w > 8192 || h > 8192)
    throw std::runtime_error("--size '" + text + "' is not WxH with both in 16..8192");
}

fs::path tool(const fs::path& bin, const std::string& name) {
  const fs::path p = bin / name;
  if (!fs::exists(p)) throw std::runtime_error(p.string() + " not found (build it, or point --bin at it)");
  return p;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ",") + s;
  return out;
}

void print_method(std::FILE* out, const Options& o) {
  std::fprintf(
      out,
      "RD benchmark: paths %s; %s, %d frames at %g fps, mmscene --supersample %d\n"
      "  rate: size of the stream file in bits / frames (ours: the whole .mmv; peers: raw .265/.264 "
      "bitstreams, .ivf for aom: 32 + 12 bytes per frame of container)\n"
      "  PSNR: RGB, peak 255, from the squared error summed over all frames, pixels and channels, "
      "against the original PNGs, one function for all (ours: mmdec's PNG frames; peers: ffmpeg "
      "decode to rgb24)\n"
      "  ffmpeg: second opinion, ffmpeg's psnr filter with both inputs as gbrp; its 'average' is the PSNR "
      "of the mean MSE over frames and R, G, B (the same definition, computed by ffmpeg); for ours from "
      "mmdec's Y4M (4:4:4 BT.709 limited), so it includes that file's RGB->YCbCr->RGB rounding\n"
      "  mmdec: mmdec --psnr's own figure (ours only)\n"
      "  ours: mmenc --quality Q (AV1 keyframes) --psnr-target T (adaptive keyframes), defaults "
      "otherwise; single-threaded\n"
      "  peers: ffmpeg from the same PNGs, -pix_fmt %s (ffmpeg's default BT.601 limited-range "
      "conversion; decoded to rgb24 with -sws_flags bicubic+accurate_rnd+full_chroma_int, i.e. "
      "interpolated chroma); x265 and x264 -preset medium -crf (their default threading, all cores), "
      "libaom-av1 -cpu-used 6 -row-mt 1 -threads 2 -crf -b:v 0; all with their default GOP (one "
      "keyframe in the sequence)\n"
      "  enc s: wall time of the encoder command (including reading the input)\n",
      join(o.paths).c_str(), o.size.c_str(), o.frames, kFps, o.supersample, o.pix_fmt.c_str());
  std::fflush(out);
}

std::string describe(const rd::RdPoint& p) {
  char text[200];
  std::snprintf(text, sizeof text, "%-5s %-9s %9.1f kbit/s %6.2f dB (ffmpeg %.2f) enc %.1f s",
                p.codec.c_str(), p.setting.c_str(), p.kbps, p.psnr, p.psnr_ffmpeg, p.encode_seconds);
  return text;
}

rd::PathResult bench_path(const Options& o, const std::string& path, int w, int h, const rd::Tools& tools,
                          const fs::path& mmscene, const std::vector<rd::Peer>& peers) {
  const fs::path dir = o.out / path;
  const rd::Scene scene =
      rd::prepare_scene(mmscene, {path, w, h, o.frames, o.supersample, kFps}, dir / "scene", o.keep);
  const rd::Job job{scene, tools, o.pix_fmt, kFps, o.keep};

  rd::PathResult r;
  r.path = path;
  r.width = w;
  r.height = h;
  r.frames = o.frames;
  r.supersample = o.supersample;
  r.fps = kFps;
  r.pix_fmt = o.pix_fmt;
  r.format_ceiling_psnr = rd::format_ceiling(job, dir / "work");
  std::fprintf(stderr, "[%s] %s round trip alone: %.2f dB\n", path.c_str(), o.pix_fmt.c_str(),
               r.format_ceiling_psnr);
  for (const rd::OursSetting& s : rd::spread(rd::ours_ladder(), o.points)) {
    r.points.push_back(rd::measure_ours(job, s, dir / "ours"));
    std::fprintf(stderr, "[%s] %s (mmdec %.2f) %s\n", path.c_str(), describe(r.points.back()).c_str(),
                 r.points.back().psnr_mmdec, r.points.back().note.c_str());
  }
  for (const rd::Peer& peer : peers) {
    for (const int crf : rd::spread(peer.crfs, o.points)) {
      r.points.push_back(rd::measure_peer(job, peer, crf, dir / peer.name));
      std::fprintf(stderr, "[%s] %s\n", path.c_str(), describe(r.points.back()).c_str());
    }
    r.bd.emplace_back(peer.name, rd::bd_rate(r.curve(peer.name), r.curve("ours")));
  }
  if (!o.keep) {
    fs::remove_all(dir / "scene");
    fs::remove_all(dir / "work");  // the format checks' directory, empty by now
  }
  return r;
}

int run(const Options& o) {
  const auto t0 = std::chrono::steady_clock::now();
  int w = 0, h = 0;
  parse_size(o.size, w, h);
  const fs::path bin = o.bin.empty() ? rd::executable_dir() : o.bin;
  const rd::Tools tools{tool(bin, "mmenc"), tool(bin, "mmdec"), o.ffmpeg};
  const fs::path mmscene = tool(bin, "mmscene");
  rd::run_capture(rd::quote(o.ffmpeg) + " -hide_banner -version");  // fails early, naming it, if missing

  std::vector<rd::Peer> peers;
  for (const std::string& name : o.peers) {
    bool found = false;
    for (const rd::Peer& p : rd::all_peers())
      if (p.name == name) peers.push_back(p), found = true;
    if (!found) throw std::runtime_error("--peers: unknown peer '" + name + "' (x265, x264, aom)");
  }
  std::vector<std::string> codecs = {"ours"}, peer_names;
  for (const rd::Peer& p : peers) codecs.push_back(p.name), peer_names.push_back(p.name);

  fs::create_directories(o.out);
  const fs::path csv = o.csv.empty() ? o.out / "rd.csv" : o.csv;
  const fs::path plot = o.out / "rd.png";
  print_method(stdout, o);
  std::vector<rd::PathResult> results;
  for (const std::string& path : o.paths) {
    results.push_back(bench_path(o, path, w, h, tools, mmscene, peers));
    rd::print_path_table(stdout, results.back());
    rd::write_csv(csv, results);  // after every path, so an interrupted run keeps what it measured
    rd::write_plot(plot, results, codecs);
  }
  rd::print_bd_table(stdout, results, peer_names);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\nwrote %s and %s; whole run %.0f s wall\n", csv.c_str(), plot.c_str(), seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "mm_rd_bench: rate-distortion of the morph-map codec against x265, x264 and libaom-av1 (ffmpeg) on "
      "mmscene camera paths.\nRenders each path, encodes it at several qualities with every codec, decodes, "
      "measures RGB PSNR against the original PNGs with one function, prints a table per path and the "
      "BD-rate of ours against each peer; writes a CSV and DIR/rd.png. Progress on stderr, tables on "
      "stdout."};
  app.add_option("-o,--out", o.out, "Work directory (renders, streams, rd.csv, rd.png)")
      ->capture_default_str();
  app.add_option("--paths", o.paths, "Camera paths, comma-separated (mmscene --path)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--size", o.size, "Frame size WxH")->capture_default_str();
  app.add_option("--frames", o.frames, "Frames per path")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  app.add_option("--supersample", o.supersample,
                 "mmscene --supersample K: K x K samples per pixel (1, the default, renders aliased detail "
                 "that no view interpolation can predict)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  app.add_option("--points", o.points,
                 "RD points per codec, spread over each codec's ladder of 7 (0: all; BD-rate needs 4)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  app.add_option("--pix-fmt", o.pix_fmt, "Pixel format the peers encode")
      ->capture_default_str()
      ->check(CLI::IsMember({"yuv420p", "yuv444p"}));
  app.add_option("--peers", o.peers, "Peers, comma-separated: x265, x264, aom")
      ->delimiter(',')
      ->capture_default_str();
  app.add_flag("--keep", o.keep,
               "Keep intermediates (renders, decoded frames, Y4M, raw RGB); an existing matching render is "
               "then reused");
  app.add_option("--csv", o.csv, "CSV output (default: DIR/rd.csv)");
  app.add_option("--bin", o.bin, "Directory of mmscene, mmenc, mmdec (default: this program's directory)");
  app.add_option("--ffmpeg", o.ffmpeg, "ffmpeg executable")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mm_rd_bench: error: %s\n", e.what());
    return 1;
  }
}
