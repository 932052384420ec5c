// mm_rd_bench: rate-distortion of our codec against x265, x264 and libaom-av1
// on mmscene camera paths and on sequences rendered elsewhere (--scene-dir,
// e.g. Blender). Each path is rendered once; every codec encodes the same PNGs
// at several quality settings, every stream is decoded back to RGB and
// measured by one function (sequence_psnr) against those PNGs, and our
// codec's BD-rate against each peer is printed per path. A benchmark, not a
// test: it prints figures and fails only when a command fails.
#include "rd_bench.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace mm::bench {
namespace {

namespace fs = std::filesystem;
constexpr double kFps = 30;  // mmenc's default --fps; the peers get the same -framerate

struct Options {
  std::string out = "rd-bench", size = "640x360", pix_fmt = "yuv420p", ffmpeg = "ffmpeg", csv, bin;
  std::vector<std::string> paths = {"slide", "orbit", "dolly", "pan"}, peers = {"x265", "x264", "aom"};
  std::vector<std::string> scene_dirs;  // --scene-dir: renders in mmenc's input layout
  int frames = 96, supersample = 1, points = 0;
  bool keep = false;
};

std::string tool(const std::string& bin, const std::string& name) {
  const std::string p = bin + "/" + name;
  if (!fs::exists(p)) throw std::runtime_error(p + " not found (build it, or point --bin at it)");
  return p;
}

// Picks `n` settings spread evenly over `ladder` (both ends kept); all of it
// when n <= 0 or n >= its size.
template <class T>
std::vector<T> spread(const std::vector<T>& ladder, int n) {
  if (n <= 0 || std::size_t(n) >= ladder.size()) return ladder;
  if (n == 1) return {ladder[ladder.size() / 2]};
  std::vector<T> out;
  for (int i = 0; i < n; ++i)
    out.push_back(ladder[std::size_t((double(i) * double(ladder.size() - 1)) / double(n - 1) + 0.5)]);
  return out;
}

// The peers' input and decode, as print_method says it.
std::string peer_method(const std::string& pix_fmt) {
  if (pix_fmt == "gbrp")
    return "RGB coded as it is, no YCbCr matrix and no chroma subsampling: x265 and libaom-av1 -pix_fmt gbrp "
           "(GBR 4:4:4, identity matrix), x264 as libx264rgb -pix_fmt rgb24 (GBR 4:4:4 too); every stream "
           "is checked to decode to gbrp, which reaches rgb24 by rearranging bytes";
  return "-pix_fmt " + pix_fmt +
         " (ffmpeg's default BT.601 limited-range conversion; decoded to rgb24 with -sws_flags "
         "bicubic+accurate_rnd+full_chroma_int, i.e. interpolated chroma)";
}

std::string dir_name(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "DIR/"
  return fs::absolute(p).lexically_normal().filename().string();
}

void print_method(const Options& o) {
  std::string paths, dirs;
  for (const std::string& s : o.paths) paths += (paths.empty() ? "" : ",") + s;
  for (const std::string& d : o.scene_dirs) dirs += (dirs.empty() ? "" : ", ") + dir_name(d) + " (" + d + ")";
  std::string material;
  if (!o.paths.empty())
    material = "mmscene paths " + paths + "; " + o.size + ", " + std::to_string(o.frames) + " frames at " +
               general(kFps) + " fps, mmscene --supersample " + std::to_string(o.supersample);
  if (!o.scene_dirs.empty())
    material += (material.empty() ? "" : "; ") + std::string("rendered sequences ") + dirs +
                ": their own size, every frame with its files, at " + general(kFps) + " fps";
  std::printf(
      "RD benchmark: %s\n"
      "  peers' pixel format: %s\n"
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
      "  peers: ffmpeg from the same PNGs, %s; x265 and x264 -preset medium -crf (their default "
      "threading, all cores), libaom-av1 -cpu-used 6 -row-mt 1 -threads 2 -crf -b:v 0; all with their "
      "default GOP (one keyframe in the sequence)\n"
      "  enc s: wall time of the encoder command (including reading the input)\n",
      material.c_str(), o.pix_fmt.c_str(), peer_method(o.pix_fmt).c_str());
  std::fflush(stdout);
}

void progress(const std::string& path, const RdPoint& p) {
  std::fprintf(stderr, "[%s] %-5s %-9s %9.1f kbit/s %6.2f dB (ffmpeg %.2f) enc %.1f s", path.c_str(),
               p.codec.c_str(), p.setting.c_str(), p.kbps, p.psnr, p.psnr_ffmpeg, p.encode_seconds);
  if (p.codec == "ours") std::fprintf(stderr, " (mmdec %.2f) %s", p.psnr_mmdec, p.note.c_str());
  std::fprintf(stderr, "\n");
}

PathResult bench_path(const Options& o, Scene scene, const Tools& tools, const std::vector<Peer>& peers) {
  const std::string dir = o.out + "/" + scene.path;
  if (scene.source.empty()) {
    scene.dir = dir + "/scene";
    prepare_scene(tools.mmscene, scene, o.keep);
  } else {
    prepare_scene_dir(scene, dir + "/input");  // the directory given is only read
  }
  const Job job{scene, tools, o.pix_fmt, o.keep};
  PathResult r;
  r.scene = scene;
  r.pix_fmt = o.pix_fmt;
  r.scene.reference.clear();
  r.format_ceiling_psnr = format_ceiling(job, dir + "/work");
  std::fprintf(stderr, "[%s] %s round trip alone: %.2f dB\n", scene.path.c_str(), o.pix_fmt.c_str(),
               r.format_ceiling_psnr);
  for (const OursSetting& s : spread(ours_ladder(), o.points)) {
    r.points.push_back(measure_ours(job, s, dir + "/ours"));
    progress(scene.path, r.points.back());
  }
  for (const Peer& peer : peers) {
    for (const int crf : spread(peer.crfs, o.points)) {
      r.points.push_back(measure_peer(job, peer, crf, dir + "/" + peer.name));
      progress(scene.path, r.points.back());
    }
    r.bd.emplace_back(peer.name, bd_rate(r.curve(peer.name), r.curve("ours")));
  }
  if (!o.keep) {
    if (scene.source.empty()) fs::remove_all(dir + "/scene");  // our render, never a --scene-dir
    fs::remove_all(dir + "/work");                             // the format checks' directory, empty by now
  }
  return r;
}

int run_bench(const Options& o) {
  const auto t0 = Clock::now();
  Scene scene;
  if (!parse_size(o.size, scene.width, scene.height))
    throw std::runtime_error("--size '" + o.size + "' is not WxH with both in 16..8192");
  scene.frames = o.frames;
  scene.supersample = o.supersample;
  scene.fps = kFps;
  const std::string bin = o.bin.empty() ? executable_dir() : o.bin;
  const Tools tools{tool(bin, "mmscene"), tool(bin, "mmenc"), tool(bin, "mmdec"), o.ffmpeg};
  capture(quote(o.ffmpeg) + " -hide_banner -version");  // fails early, naming it, if missing
  std::vector<Peer> peers;
  for (const std::string& name : o.peers) {
    const std::vector<Peer> all = all_peers(o.pix_fmt);
    const auto p = std::find_if(all.begin(), all.end(), [&](const Peer& q) { return q.name == name; });
    if (p == all.end()) throw std::runtime_error("--peers: unknown peer '" + name + "' (x265, x264, aom)");
    peers.push_back(*p);
  }
  // The names in the tables, one per path or directory, each its own work directory.
  std::vector<std::string> names = o.paths;
  for (const std::string& d : o.scene_dirs) {
    if (!fs::is_regular_file(fs::path(d) / "transforms.json"))
      throw std::runtime_error("--scene-dir " + d + ": no transforms.json in it");
    names.push_back(dir_name(d));
  }
  if (names.empty()) throw std::runtime_error("nothing to measure: no --paths and no --scene-dir");
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (names[i] == names[j])
        throw std::runtime_error("two paths or --scene-dir directories named '" + names[i] +
                                 "' (the tables and the work directory name them by it)");
  fs::create_directories(o.out);
  const std::string csv = o.csv.empty() ? o.out + "/rd.csv" : o.csv, png = o.out + "/rd.png";
  print_method(o);
  std::vector<PathResult> results;
  for (std::size_t i = 0; i < names.size(); ++i) {
    Scene here = scene;
    here.path = names[i];
    if (i >= o.paths.size()) here.source = o.scene_dirs[i - o.paths.size()];
    results.push_back(bench_path(o, here, tools, peers));
    print_path_table(results.back());
    write_rd_csv(csv, results);  // after every path, so an interrupted run keeps what it measured
  }
  print_bd_table(results, o.peers);
  std::printf("\nwrote %s; whole run %.0f s wall\n", csv.c_str(), ms_since(t0) / 1000);
  plot(csv, png);
  return 0;
}

}  // namespace
}  // namespace mm::bench

int main(int argc, char** argv) {
  mm::bench::Options o;
  CLI::App app{
      "mm_rd_bench: rate-distortion of the morph-map codec against x265, x264 and libaom-av1 (ffmpeg) on "
      "mmscene camera paths and on sequences rendered elsewhere (--scene-dir).\nRenders each path, encodes "
      "it at several qualities with every codec, decodes, "
      "measures RGB PSNR against the original PNGs with one function, prints a table per path and the "
      "BD-rate of ours against each peer; writes a CSV and DIR/rd.png (plot.py). Progress on stderr, "
      "tables on stdout."};
  app.add_option("-o,--out", o.out, "Work directory (renders, streams, rd.csv, rd.png)")
      ->capture_default_str();
  app.add_option("--paths", o.paths,
                 "Camera paths, comma-separated (mmscene --path: slide, orbit, dolly, pan, walk, ...); "
                 "none by default when --scene-dir is given")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option(
         "--scene-dir", o.scene_dirs,
         "An already-rendered sequence instead of (or after) the mmscene paths: DIR in the layout "
         "mmenc reads (DIR/transforms.json, docs/input.md; scripts/render-blender writes it). "
         "Named by DIR's basename; its own size, and its frames up to the first whose colour or depth "
         "file is missing (--size, --frames and --supersample do not apply). Repeatable or "
         "comma-separated")
      ->delimiter(',');
  app.add_option("--size", o.size, "Frame size WxH of the mmscene paths")->capture_default_str();
  app.add_option("--frames", o.frames, "Frames per mmscene path")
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
  app.add_option("--pix-fmt", o.pix_fmt,
                 "Pixel format the peers encode: yuv420p or yuv444p (BT.601 limited range from the PNGs), or "
                 "gbrp: RGB without conversion or chroma loss (x265 and libaom-av1 -pix_fmt gbrp, x264 as "
                 "libx264rgb -pix_fmt rgb24), decoded back to RGB without any YCbCr step")
      ->capture_default_str()
      ->check(CLI::IsMember({"yuv420p", "yuv444p", "gbrp"}));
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
  if (!o.scene_dirs.empty() && app.count("--paths") == 0) o.paths.clear();
  try {
    return mm::bench::run_bench(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mm_rd_bench: error: %s\n", e.what());
    return 1;
  }
}
