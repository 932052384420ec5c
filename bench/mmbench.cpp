// mmbench: in-between decode time against error. For each size and
// mmscene path it renders one arc in memory, encodes it at each quadtree
// threshold and times the decoder's synthesis of every in-between in both
// resampling modes on one and two threads; beside it, in the same run, a floor
// pass and three peers on the same frames. Then the goals, decoder peak memory
// and encoder speed. `mmbench --help` lists the options.
#include "mmbench.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "mm/encoder/arc_encoder.h"
#include "mm/encoder/keyframe_encoder.h"

namespace mm::bench {
namespace {

long long pixels(const std::string& size) {
  int w = 0, h = 0;
  parse_size(size, w, h);
  return (long long)w * h;
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five;
  in >> one >> five;
  return one + " (1 min), " + five + " (5 min)";
}

// A directory of its own under the system temporary directory, removed at the end.
struct TempDir {
  std::string path = (std::filesystem::temp_directory_path() / "mmbench.XXXXXX").string();
  TempDir() {
    if (!mkdtemp(path.data())) throw std::runtime_error("cannot create a temporary directory");
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

// "Maximum resident set size (kbytes): N" of /usr/bin/time -v; -1 on failure.
long mmdec_rss_kb(const std::string& mmdec, const std::string& args, const std::string& dir) {
  const std::string report = dir + "/time.txt", key = "Maximum resident set size (kbytes):";
  try {
    run("/usr/bin/time -v -o " + quote(report) + " " + quote(mmdec) + " " + args + " > /dev/null");
  } catch (const std::exception&) {
    return -1;
  }
  std::ifstream in(report);
  for (std::string line; std::getline(in, line);)
    if (const auto at = line.find(key); at != std::string::npos)
      return std::stol(line.substr(at + key.size()));
  return -1;
}

// Encoder speed at 1280x720 when that size is run, else at the largest.
std::string encoder_speed_size(const Options& o) {
  std::string best = o.sizes[0];
  for (const std::string& s : o.sizes)
    if (pixels(s) > pixels(best)) best = s;
  return std::find(o.sizes.begin(), o.sizes.end(), "1280x720") != o.sizes.end() ? "1280x720" : best;
}

}  // namespace

// mmdec decoding a whole stream (two arcs of the first path, AV1 keyframes
// as mmenc writes them by default) under /usr/bin/time -v.
void report_decoder_memory(const Options& o, const std::string& size, const std::string& dir) {
  const std::string tools = o.tool_dir + "/", scene = dir + "/scene", stream = dir + "/scene.mmv";
  const int frames = 2 * o.spacing + 1;
  std::printf(
      "\nDecoder peak memory: %s, %s path, %d frames (keyframes every %d), AV1 keyframes (mmenc "
      "defaults)\n",
      size.c_str(), o.paths[0].c_str(), frames, o.spacing);
  try {
    run(quote(tools + "mmscene") + " --path " + quote(o.paths[0]) + " --frames " + std::to_string(frames) +
        " --size " + size + " -o " + quote(scene) + " > /dev/null");
    run(quote(tools + "mmenc") + " " + quote(scene + "/transforms.json") + " -o " + quote(stream) +
        " --keyint " + std::to_string(o.spacing) + " -q");
  } catch (const std::exception&) {
    std::printf("  could not render or encode with %s (need mmscene and mmenc built)\n", tools.c_str());
    return;
  }
  const double frame_mb = double(pixels(size)) * 3 / 1e6;
  std::printf(
      "  one RGB frame: %.2f MB; stream: %.2f MB; mmdec --md5 (decodes every frame, writes only "
      "hashes)\n",
      frame_mb, double(std::filesystem::file_size(stream)) / 1e6);
  // The process with its libraries loaded and nothing decoded, so what
  // decoding adds can be told apart from the code's own pages.
  const long base_kb = mmdec_rss_kb(tools + "mmdec", "--help", dir);
  const std::string s = quote(stream) + " --md5 -q ";
  for (const auto& [what, args] :
       {std::pair<const char*, std::string>{"mmdec --help (no decoding)", "--help"},
        {"all frames, --threads 1", s + "--threads 1"},
        {"all frames, --threads 2", s + "--threads 2"},
        {"keyframe 0 only, --threads 1", s + "--threads 1 --frames 0:0"}}) {
    const long kb = mmdec_rss_kb(tools + "mmdec", args, dir);
    if (kb < 0 || base_kb < 0) {
      std::printf("  %-30s failed\n", what);
      continue;
    }
    const double mb = double(kb) * 1024 / 1e6, added = double(kb - base_kb) * 1024 / 1e6;
    std::printf(
        "  %-30s Maximum resident set size %7.1f MB; above --help: %7.1f MB = %5.1f frames of %s RGB\n", what,
        mb, added, added / frame_mb, size.c_str());
  }
}

void EncoderSpeed::add(const testing::MuseumArc& arc) {
  enc::ArcSettings settings;  // 1 px, as mmenc by default
  settings.motion_model = kMotionModel;
  arc_ms_ += median_timing(reps_, [&] {
               enc::encode_planar_arc(arc.a(), arc.b(), arc.inbetween(), settings);
             }).wall_ms;
  enc::KeyframeSettings key;  // quality 80, speed 6: mmenc's defaults
  key.lossless = false;
  for (const RgbImage* img : {&arc.frames.front().color, &arc.frames.back().color})
    keyframe_ms_ += median_timing(reps_, [&] { enc::encode_keyframe(*img, key); }).wall_ms;
  std::vector<const RgbImage*> frames;
  for (const auto& f : arc.frames) frames.push_back(&f.color);
  write_raw(raw_file(), frames, arcs_ > 0);
  width_ = arc.frames[0].color.width;
  height_ = arc.frames[0].color.height;
  ++arcs_;
  frames_ += int(arc.frames.size());
  inbetweens_ += int(arc.frames.size()) - 2;
  keyframes_ += 2;
}

void EncoderSpeed::report() const {
  if (arcs_ == 0) return;
  std::printf(
      "\nEncoder speed at %dx%d: %d arcs, %d frames (%d in-betweens, %d keyframes); ours on one thread\n",
      width_, height_, arcs_, frames_, inbetweens_, keyframes_);
  std::printf("  morph maps (encode_arc, 1 px, auto model):  %7.2f fps of in-betweens (%.0f ms per arc)\n",
              1000.0 * inbetweens_ / arc_ms_, arc_ms_ / arcs_);
  std::printf("  keyframes (AV1 intra, quality 80, speed 6): %7.2f fps (%.0f ms per keyframe)\n",
              1000.0 * keyframes_ / keyframe_ms_, keyframe_ms_ / keyframes_);
  // A stream of such arcs codes one new keyframe per arc.
  const double spacing = double(inbetweens_) / arcs_ + 1;
  std::printf("  both, one keyframe per arc of %.0f frames:  %7.2f fps\n", spacing,
              1000.0 * spacing / (arc_ms_ / arcs_ + keyframe_ms_ / keyframes_));
  const std::string input = "ffmpeg -hide_banner -v error -nostdin -f rawvideo -pix_fmt rgb24 -s " +
                            std::to_string(width_) + "x" + std::to_string(height_) + " -r 30 -i " +
                            quote(raw_file()) + " -c:v libx265 -preset medium -pix_fmt yuv420p -x265-params ";
  for (const auto& [what, params] :
       {std::pair{"x265 -preset medium, yuv420p, default threads", "log-level=error"},
        std::pair{"x265 -preset medium, yuv420p, one thread", "log-level=error:pools=1:frame-threads=1"}}) {
    const std::string cmd = input + params + " -f hevc -y /dev/null";
    try {
      const double ms = median_timing(reps_, [&] { run(cmd); }).wall_ms;
      std::printf("  %-44s %7.2f fps (%d frames in %.0f ms, ffmpeg process wall time)\n", what,
                  1000.0 * frames_ / ms, frames_, ms);
    } catch (const std::exception&) {
      std::printf("  %-44s failed: %s\n", what, cmd.c_str());
    }
  }
}

namespace {

// Every row of one size and path.
std::vector<Measurement> measure_arc(const Options& o, const std::string& size, const std::string& path,
                                     const testing::MuseumArc& arc, const std::string& tmp,
                                     std::string& notes, std::vector<StageTimes>& stages) {
  std::vector<Measurement> rows;
  std::vector<std::uint32_t> t;
  for (const double thr : o.thresholds) {
    if (thr == 0 && o.threshold0_max_pixels >= 0 && pixels(size) > o.threshold0_max_pixels) {
      if (path == o.paths[0])
        notes += "  threshold 0 not encoded at " + size +
                 " (about one block per pixel: at 1280x720 already ~14 s per arc to encode and ~0.1 s per "
                 "in-between to decode; --threshold0-all to include)\n";
      continue;
    }
    std::fprintf(stderr, "mmbench: %s %s: mm at %g px\n", size.c_str(), path.c_str(), thr);
    for (Measurement& m : measure_codec(arc, path, thr, o.reps, t, stages)) rows.push_back(std::move(m));
  }
  if (!o.peers) return rows;
  if (t.empty()) {  // no threshold run here: the encoder's t alone
    enc::ArcSettings s;
    s.threshold_px = 4;
    s.motion_model = kMotionModel;
    t = enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), s).t;
  }
  std::fprintf(stderr, "mmbench: %s %s: peers\n", size.c_str(), path.c_str());
  rows.push_back(measure_zbuffer(arc, path, t, o.reps));
  rows.push_back(measure_warpframe(arc, path, o.reps));
  rows.push_back(measure_minterpolate(arc, path, tmp, o.peer_reps));
  return rows;
}

// Every path at one size, then one floor for them all: the median of one
// measurement per path, so a burst of load during one does not set it.
void measure_size(const Options& o, const std::string& size, const std::string& tmp,
                  std::vector<Measurement>& rows, std::vector<StageTimes>& stages, std::string& notes,
                  std::optional<EncoderSpeed>& speed) {
  int w = 0, h = 0;
  parse_size(size, w, h);
  std::vector<double> cold, hot;
  const std::size_t first = rows.size();
  for (const std::string& path : o.paths) {
    const auto kind = scene::parse_path_kind(path);
    if (!kind) throw std::runtime_error("unknown path '" + path + "'");
    std::fprintf(stderr, "mmbench: %s %s: rendering\n", size.c_str(), path.c_str());
    const testing::MuseumArc arc = testing::render_museum_arc(*kind, 60, 0, o.spacing, w, h);
    const Floor f = measure_floor(arc.frames.front().color, arc.frames.back().color, o.floor_reps);
    cold.push_back(f.cold_ms);
    hot.push_back(f.hot_ms);
    for (Measurement& m : measure_arc(o, size, path, arc, tmp, notes, stages)) rows.push_back(std::move(m));
    if (speed && size == encoder_speed_size(o)) {
      std::fprintf(stderr, "mmbench: %s %s: encoder speed\n", size.c_str(), path.c_str());
      speed->add(arc);
    }
  }
  for (std::size_t i = first; i < rows.size(); ++i) {
    rows[i].floor_ms = median(cold);
    rows[i].floor_hot_ms = median(hot);
  }
  std::printf("floor at %s: %.3f ms from memory, %.3f ms in cache (per path:", size.c_str(), median(cold),
              median(hot));
  for (std::size_t i = 0; i < cold.size(); ++i) std::printf(" %.3f/%.3f", cold[i], hot[i]);
  std::printf(")\n");
}

void print_method(const Options& o) {
  std::printf(
      "mmbench: museum scene, keyframes %d frames apart (frames 0 and %d of a 60-frame path), %d "
      "in-betweens per arc\n",
      o.spacing, o.spacing, o.spacing - 1);
  std::printf(
      "Timings are medians of %d runs (fewer, down to 3, where they would pass 4 s; ffmpeg: %d; floor: "
      "%d) on a machine shared with other work:\nload average %s at the start.\n",
      o.reps, o.peer_reps, o.floor_reps, load_average().c_str());
  std::printf(
      "The floor: out[i] = (a[i] + b[i] + 1) >> 1 over the RGB bytes of the two keyframes (reads "
      "two frames, writes one;\nvectorised loop), with the caches flushed before each run (x floor uses "
      "this); also shown: the same pass with the frames in cache.\n");
  std::printf(
      "mm rows: encode_planar_arc (bitstream 2.0: each keyframe's planar geometry, motion_model 2; t "
      "from encode_arc with motion_model %d); decode = mm::core::synthesize of every "
      "in-between, steady state (scratch\nreused); bilinear is the sub-pixel mode.\n",
      kMotionModel);
}

int run_bench(const Options& o) {
  const auto start = Clock::now();
  print_method(o);
  TempDir tmp;
  std::optional<EncoderSpeed> speed;
  if (o.encoder_speed) speed.emplace(tmp.path, std::max(3, o.peer_reps));
  std::vector<Measurement> rows;
  std::vector<StageTimes> stages;  // per threshold, mode and path
  std::string notes;
  for (const std::string& size : o.sizes) measure_size(o, size, tmp.path, rows, stages, notes, speed);
  const std::vector<Measurement> combined = combine_paths(rows);
  print_table(rows, combined);
  if (!notes.empty()) std::printf("\nNot measured:\n%s", notes.c_str());
  print_pareto(combined);
  print_goals(combined);
  print_stages(stages);
  std::string largest = o.sizes[0];
  for (const std::string& s : o.sizes)
    if (pixels(s) > pixels(largest)) largest = s;
  if (o.memory) report_decoder_memory(o, largest, tmp.path);
  if (speed) speed->report();
  std::vector<Measurement> all = rows;
  all.insert(all.end(), combined.begin(), combined.end());
  const std::string csv = !o.csv.empty() ? o.csv : o.png.empty() ? "" : tmp.path + "/mmbench.csv";
  if (!csv.empty()) write_measurements(csv, all);
  if (!o.csv.empty())
    std::printf("\nwrote %s (%zu rows: per path, then path \"all\")\n", csv.c_str(), all.size());
  if (!o.png.empty()) plot(csv, o.png);
  std::printf("mmbench: %.0f s; load average %s at the end\n", ms_since(start) / 1000,
              load_average().c_str());
  return 0;
}

}  // namespace
}  // namespace mm::bench

int main(int argc, char** argv) {
  using namespace mm::bench;
  CLI::App app{
      "mmbench: in-between decode time against error for the morph-map decoder, the per-pixel "
      "Z-buffer warp, OpenCV warpFrame + inpaint and ffmpeg minterpolate, on arcs of the museum scene; "
      "a floor pass, goals, decoder peak memory and encoder speed",
      "mmbench"};
  Options o;
  bool quick = false, no_peers = false, no_memory = false, no_speed = false, threshold0_all = false;
  app.add_option("--sizes", o.sizes, "Frame sizes WxH,...")->delimiter(',')->capture_default_str();
  app.add_option("--paths", o.paths, "mmscene paths NAME,...")->delimiter(',')->capture_default_str();
  app.add_option("--thresholds", o.thresholds, "Quadtree thresholds, px")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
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
  app.add_option("--png", o.png, "Draw the time-vs-PSNR chart to FILE (plot.py, matplotlib)");
  app.add_flag("--quick", quick,
               "Smoke run: 256x256, slide and dolly, thresholds 1 and 4, spacing 4, 2 reps (memory and "
               "encoder speed are measured at the largest of --sizes, here 256x256)");
  app.add_flag("--threshold0-all", threshold0_all, "Encode threshold 0 at every size (slow at 1920x1080)");
  app.add_flag("--no-peers", no_peers, "Skip zbuffer, opencv-warpframe and minterpolate");
  app.add_flag("--no-memory", no_memory, "Skip the mmdec peak-memory run");
  app.add_flag("--no-encoder-speed", no_speed, "Skip the encoder-speed figures");
  CLI11_PARSE(app, argc, argv);
  if (quick) {
    o.sizes = {"256x256"};
    o.paths = {"slide", "dolly"};
    o.thresholds = {1, 4};
    o.spacing = 4;
    o.reps = 2;
    o.peer_reps = 1;
    o.floor_reps = 11;
  }
  int w = 0, h = 0;
  for (const std::string& s : o.sizes)
    if (!parse_size(s, w, h)) {
      std::fprintf(stderr, "mmbench: --sizes: '%s' is not WxH with 16 <= W,H <= 8192\n", s.c_str());
      return 2;
    }
  if (threshold0_all) o.threshold0_max_pixels = -1;
  o.peers = !no_peers;
  o.memory = !no_memory;
  o.encoder_speed = !no_speed;
  o.tool_dir = executable_dir();
  try {
    return run_bench(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmbench: %s\n", e.what());
    return 1;
  }
}
