// mmscene: renders the built-in museum scene along a camera path, writing the
// input format mmenc reads (transforms.json + PNG colour + EXR depth).
#include <stdlib.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "common/cli_util.h"
#include "input/sequence_reader.h"
#include "io/image_io.h"
#include "scene_writer/scene_writer.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The most square factorisation cols x rows = n with cols >= rows.
mm::scene::LatticeSize square_lattice(int n) {
  int rows = 1;
  for (int r = 1; r * r <= n; ++r)
    if (n % r == 0) rows = r;
  return {n / rows, rows};
}

struct Options {
  std::string path_name = "orbit", size_text = "640x360", grid_text, out_dir, cameras_json, only_frames_text,
              pixels_dir;
  int frames = 60, supersample = 1, threads = 0;
  bool sky = false, sprite = false, glossy = false, only_frames = false, depth_only = false;
};

// What one run rendered, for the report and DIR/render_log.json.
struct RunResult {
  mm::scene::SubsetReport report;
  std::vector<double> seconds;  // per frame of the sequence: render and write
  double total_seconds = 0;
};

const char* pass_name(const Options& o) {
  return o.depth_only ? "depth" : !o.pixels_dir.empty() ? "pixels" : "full";
}

void add_options(CLI::App& app, Options& o) {
  app.add_option("--path", o.path_name, "Camera path: slide, orbit, dolly, pan, walk, static, grid")
      ->capture_default_str();
  app.add_option("--frames", o.frames, "Number of frames (grid: cols*rows)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--size", o.size_text, "Frame size WxH")->capture_default_str();
  app.add_option("--supersample", o.supersample,
                 "K: K x K colour samples per pixel, box-filtered (depth stays at the pixel centre)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  app.add_option("--grid", o.grid_text,
                 "Lattice COLSxROWS for --path grid (default: most square for --frames)");
  app.add_option("--threads", o.threads, "Render threads (0: all cores)")->capture_default_str();
  app.add_flag("--sky", o.sky, "Open the ceiling: sky at infinity (depth +inf in the EXR) above the walls");
  app.add_flag("--sprite", o.sprite,
               "Render only the checker ball on its pedestal, as a sprite: RGBA PNGs, alpha 0 (and depth "
               "+inf) where the object is not; encode with mmenc --alpha");
  app.add_option(
      "--cameras", o.cameras_json,
      "Render exactly the cameras of a transforms.json-style FILE (pose and intrinsics, w and h; no "
      "images needed) instead of a path, e.g. to check mmdec --camera against the truth");
  app.add_flag("--glossy", o.glossy,
               "A view-dependent material: a glossy (Blinn-Phong) highlight on the spheres, so their colour "
               "depends on the viewpoint (depth unchanged)");
  app.add_option(
         "--only-frames", o.only_frames_text,
         "Render and write only these frames, e.g. 0,8,16 or 0-4,9 (issue 18's --frames LIST; --frames "
         "is the count). transforms.json still lists every frame; the others are cameras only, with no "
         "file_path or depth_file_path")
      ->each([&o](const std::string&) { o.only_frames = true; });
  app.add_option(
      "--pixels", o.pixels_dir,
      "MASKDIR: render frame i only if MASKDIR/frame_NNNNN.png exists (8-bit grey, the frame size, "
      "255 = render this pixel), and only its masked pixels: RGBA PNGs with alpha 0 (colour 0, "
      "depth +inf) elsewhere. Prints the primary rays cast per frame and in total");
  app.add_flag(
      "--depth-only", o.depth_only,
      "The cheap depth pass: one primary ray per pixel centre and no shading, writing only "
      "DIR/depth/frame_NNNNN.exr (bit-identical to the full render's depth; --supersample and --glossy do "
      "not change it) for every frame or the --only-frames ones; transforms.json gives those frames "
      "depth_file_path and no file_path. Prints the rays cast per frame and in total. Deletes nothing: "
      "DIR/images is not touched and depth files of frames it does not render are left (unlisted), but "
      "DIR/transforms.json is replaced by this pass's, so keep each pass in its own DIR to keep its "
      "transforms.json. Not with --pixels or --sprite");
  app.add_option("-o,--output", o.out_dir, "Output directory (created if missing)")->required();
}

// The path's settings from the options; false with a message on stderr.
bool path_settings(const Options& o, mm::scene::SequenceSettings& settings) {
  const auto kind = mm::scene::parse_path_kind(o.path_name);
  if (!kind) {
    std::fprintf(stderr, "mmscene: unknown --path '%s' (slide, orbit, dolly, pan, walk, static, grid)\n",
                 o.path_name.c_str());
    return false;
  }
  const auto size = mm::cli::parse_size(o.size_text, 16384);
  if (!size) {
    std::fprintf(stderr, "mmscene: --size '%s' is not WxH with 1 <= W,H <= 16384\n", o.size_text.c_str());
    return false;
  }
  settings.path = *kind;
  settings.frames = o.frames;
  settings.render = {size->a, size->b, o.supersample, o.threads, o.sky, o.sprite, o.glossy};
  if (*kind == mm::scene::PathKind::grid) {
    if (!o.grid_text.empty()) {
      const auto g = mm::cli::parse_size(o.grid_text, 4096);
      if (!g) {
        std::fprintf(stderr, "mmscene: --grid '%s' is not COLSxROWS\n", o.grid_text.c_str());
        return false;
      }
      settings.lattice = {g->a, g->b};
      settings.frames = g->a * g->b;
    } else {
      settings.lattice = square_lattice(o.frames);
    }
  } else if (!o.grid_text.empty()) {
    std::fprintf(stderr, "mmscene: --grid applies only to --path grid\n");
    return false;
  }
  return true;
}

// --only-frames and --pixels, checked against the frame count.
bool parse_subset(const Options& o, int frame_count, mm::scene::FrameSubset& subset) {
  if (o.only_frames) {
    std::string error;
    subset.only_frames = mm::scene::parse_frame_list(o.only_frames_text, frame_count, error);
    if (!subset.only_frames) {
      std::fprintf(stderr, "mmscene: --only-frames '%s': %s (%d frames: 0-%d)\n", o.only_frames_text.c_str(),
                   error.c_str(), frame_count, frame_count - 1);
      return false;
    }
  }
  if (!o.pixels_dir.empty()) {
    if (!std::filesystem::is_directory(o.pixels_dir)) {
      std::fprintf(stderr, "mmscene: --pixels '%s' is not a directory\n", o.pixels_dir.c_str());
      return false;
    }
    subset.pixel_masks = o.pixels_dir;
  }
  return true;
}

// Per frame and in total, for --pixels (and the total for --only-frames).
void print_report(const Options& o, const mm::scene::SubsetReport& report) {
  if (!o.pixels_dir.empty() || o.depth_only)
    for (std::size_t i = 0; i < report.rendered.size(); ++i)
      if (report.rendered[i])
        std::printf("mmscene: frame %zu: %llu pixels, %llu rays\n", i,
                    static_cast<unsigned long long>(report.masked_pixels[i]),
                    static_cast<unsigned long long>(report.rays[i]));
  if (!o.pixels_dir.empty() || o.only_frames || o.depth_only)
    std::printf("mmscene: rendered %d of %zu frames, %llu rays cast in total\n", report.frames_rendered,
                report.rendered.size(), static_cast<unsigned long long>(report.total_rays));
}

// DIR/render_log.json: what each frame cost. One entry per (frame, pass):
// the entries of an earlier log in DIR for any other (frame, pass) are kept,
// so the passes of issue 18 may share a DIR or not. Written to a temporary
// name and renamed.
void write_render_log(const fs::path& dir, const char* pass, const RunResult& run) {
  const fs::path file = dir / "render_log.json";
  std::map<std::pair<int, std::string>, nlohmann::json> entries;
  if (fs::exists(file)) {
    try {
      std::ifstream in(file);
      const nlohmann::json old = nlohmann::json::parse(in);
      for (const auto& e : old.at("frames"))
        entries[{e.at("frame").get<int>(), e.at("pass").get<std::string>()}] = e;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mmscene: %s is not a render log (%s): replacing it\n", file.string().c_str(),
                   e.what());
      entries.clear();
    }
  }
  const auto& r = run.report;
  for (std::size_t i = 0; i < r.rendered.size(); ++i) {
    if (!r.rendered[i]) continue;
    entries[{int(i), pass}] = {{"frame", int(i)},
                               {"pass", pass},
                               {"pixels", r.masked_pixels[i]},
                               {"rays", r.rays[i]},
                               {"seconds", std::round(run.seconds[i] * 1e6) / 1e6}};
  }
  nlohmann::json frames = nlohmann::json::array(), by_pass = nlohmann::json::object();
  std::uint64_t pixels = 0, rays = 0;
  double seconds = 0;
  for (auto& [key, e] : entries) {
    const std::uint64_t p = e.value("pixels", std::uint64_t(0)), n = e.value("rays", std::uint64_t(0));
    const double t = e.value("seconds", 0.0);
    pixels += p;
    rays += n;
    seconds += t;
    nlohmann::json& b = by_pass[key.second];
    if (b.is_null())
      b = {{"frames", 0}, {"pixels", std::uint64_t(0)}, {"rays", std::uint64_t(0)}, {"seconds", 0.0}};
    b["frames"] = b["frames"].get<int>() + 1;
    b["pixels"] = b["pixels"].get<std::uint64_t>() + p;
    b["rays"] = b["rays"].get<std::uint64_t>() + n;
    b["seconds"] = std::round((b["seconds"].get<double>() + t) * 1e6) / 1e6;
    frames.push_back(std::move(e));
  }
  const nlohmann::json doc = {{"generator", "mmscene"},
                              {"frames", std::move(frames)},
                              {"totals",
                               {{"frames", entries.size()},
                                {"pixels", pixels},
                                {"rays", rays},
                                {"seconds", std::round(seconds * 1e6) / 1e6},
                                {"by_pass", std::move(by_pass)}}}};
  mm::io::write_text_file(file, doc.dump(1) + "\n");
}

// A temporary directory, removed with its contents at the end of the scope.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string name = (fs::temp_directory_path() / "mmscene-XXXXXX").string();
    if (!mkdtemp(name.data())) throw std::runtime_error("cannot create a temporary directory in " + name);
    path = name;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

// --depth-only: renders the depth of `cameras` (those of the subset) into
// DIR/depth and writes DIR/transforms.json. `camera_only` writes the
// transforms.json of the same frames with nothing rendered into the directory
// it is given (the scene writer's own format, so both passes describe frames
// alike); its entries get depth_file_path here. Deletes nothing but the stale
// DIR/transforms.json, which it replaces last.
template <class CameraOnly>
RunResult write_depth_only(const fs::path& dir, const std::vector<mm::Camera>& cameras,
                           const mm::scene::RenderSettings& render, const mm::scene::FrameSubset& subset,
                           const CameraOnly& camera_only, const mm::scene::ProgressFn& progress) {
  nlohmann::json doc;
  {
    TempDir tmp;
    fs::create_directories(tmp.path / "no_masks");
    mm::scene::FrameSubset none;
    none.pixel_masks = tmp.path / "no_masks";  // no mask files: no frame is rendered
    camera_only(tmp.path / "out", none);
    std::ifstream in(tmp.path / "out" / "transforms.json");
    doc = nlohmann::json::parse(in);
  }
  fs::create_directories(dir / "depth");
  fs::remove(dir / "transforms.json");
  RunResult run;
  auto& r = run.report;
  const std::size_t n = cameras.size();
  r.rendered.assign(n, false);
  r.rays.assign(n, 0);
  r.masked_pixels.assign(n, 0);
  run.seconds.assign(n, 0.0);
  const auto start = Clock::now();
  for (std::size_t i = 0; i < n; ++i) {
    const bool wanted = !subset.only_frames ||
                        std::binary_search(subset.only_frames->begin(), subset.only_frames->end(), int(i));
    if (wanted) {
      const auto t0 = Clock::now();
      const mm::scene::RenderedFrame f = mm::scene::render_museum_depth(cameras[i], render);
      char name[48];
      std::snprintf(name, sizeof name, "depth/frame_%05d.exr", int(i));
      mm::io::write_depth_exr(dir / name, f.depth);
      doc["frames"][i]["depth_file_path"] = name;
      r.rendered[i] = true;
      r.rays[i] = f.rays;
      r.masked_pixels[i] = std::uint64_t(render.width) * std::uint64_t(render.height);
      r.total_rays += f.rays;
      ++r.frames_rendered;
      run.seconds[i] = std::chrono::duration<double>(Clock::now() - t0).count();
    }
    if (progress) progress(int(i) + 1, int(n));
  }
  auto& meta = doc["mm_scene"];
  meta.erase("pixels");
  meta["depth_only"] = true;
  meta["frames_rendered"] = r.frames_rendered;
  meta["rays"] = r.total_rays;
  mm::io::write_text_file(dir / "transforms.json", doc.dump(2) + "\n");
  run.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return run;
}

// Runs `write` (the scene writer), timing each frame from its progress calls.
template <class Write>
RunResult timed(int frames, const Write& write, const mm::scene::ProgressFn& progress) {
  RunResult run;
  run.seconds.assign(std::size_t(frames), 0.0);
  const auto start = Clock::now();
  auto last = start;
  run.report = write([&](int done, int total) {
    const auto now = Clock::now();
    if (done >= 1 && done <= frames)
      run.seconds[std::size_t(done - 1)] = std::chrono::duration<double>(now - last).count();
    last = now;
    if (progress) progress(done, total);
  });
  run.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return run;
}

// --cameras: exactly the cameras of a file.
int render_cameras(const Options& o) {
  std::vector<mm::Camera> cameras;
  int w = 0, h = 0;
  try {
    const mm::input::SequenceInfo seq = mm::input::read_cameras(o.cameras_json);
    for (const auto& f : seq.frames) cameras.push_back(f.camera);
    w = seq.width;
    h = seq.height;
  } catch (const mm::input::InputError& e) {
    std::fprintf(stderr, "mmscene: %s\n", e.what());
    return 2;
  }
  mm::scene::FrameSubset subset;
  if (!parse_subset(o, int(cameras.size()), subset)) return 2;
  mm::cli::Progress bar("mmscene", isatty(STDERR_FILENO) != 0);
  const mm::scene::ProgressFn progress = [&](int done, int total) { bar.update(done, total); };
  const mm::scene::RenderSettings render{w, h, o.supersample, o.threads, o.sky, o.sprite, o.glossy};
  RunResult run;
  try {
    if (o.depth_only) {
      run = write_depth_only(
          o.out_dir, cameras, render, subset,
          [&](const fs::path& d, const mm::scene::FrameSubset& s) {
            mm::scene::write_cameras(d, cameras, render, {}, s);
          },
          progress);
    } else {
      run = timed(
          int(cameras.size()),
          [&](const mm::scene::ProgressFn& p) {
            return mm::scene::write_cameras(o.out_dir, cameras, render, p, subset);
          },
          progress);
    }
    write_render_log(o.out_dir, pass_name(o), run);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmscene: %s\n", e.what());
    return 1;
  }
  print_report(o, run.report);
  std::printf("mmscene: %zu cameras of %s at %dx%d (supersample %d%s) -> %s/transforms.json in %.2f s\n",
              cameras.size(), o.cameras_json.c_str(), w, h, o.supersample, o.depth_only ? ", depth only" : "",
              o.out_dir.c_str(), run.total_seconds);
  return 0;
}

// A camera path.
int render_path(const Options& o) {
  mm::scene::SequenceSettings settings;
  if (!path_settings(o, settings)) return 2;
  if (!parse_subset(o, settings.frames, settings.subset)) return 2;
  mm::cli::Progress bar("mmscene", isatty(STDERR_FILENO) != 0);
  const mm::scene::ProgressFn progress = [&](int done, int total) { bar.update(done, total); };
  RunResult run;
  try {
    if (o.depth_only) {
      // The cameras write_sequence renders.
      const auto path = mm::scene::make_camera_path(settings.path, settings.frames, settings.lattice);
      std::vector<mm::Camera> cameras(path.size());
      for (std::size_t i = 0; i < path.size(); ++i) {
        cameras[i].k = mm::scene::default_intrinsics(settings.render.width, settings.render.height);
        cameras[i].cam_to_world = path[i].cam_to_world;
      }
      run = write_depth_only(
          o.out_dir, cameras, settings.render, settings.subset,
          [&](const fs::path& d, const mm::scene::FrameSubset& s) {
            mm::scene::SequenceSettings none = settings;
            none.subset = s;
            mm::scene::write_sequence(d, none);
          },
          progress);
    } else {
      run = timed(
          settings.frames,
          [&](const mm::scene::ProgressFn& p) { return mm::scene::write_sequence(o.out_dir, settings, p); },
          progress);
    }
    write_render_log(o.out_dir, pass_name(o), run);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmscene: %s\n", e.what());
    return 1;
  }
  print_report(o, run.report);
  std::printf(
      "mmscene: %s path, %d frames at %dx%d (supersample %d%s) -> %s/transforms.json in %.2f s (%.1f "
      "ms/frame)\n",
      o.path_name.c_str(), settings.frames, settings.render.width, settings.render.height, o.supersample,
      o.depth_only ? ", depth only" : "", o.out_dir.c_str(), run.total_seconds,
      1000.0 * run.total_seconds / settings.frames);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mmscene: render the built-in museum scene (deterministic ray caster, diffuse shading;\n"
      "--glossy adds highlights on the spheres)\n"
      "along a camera path. Writes DIR/transforms.json (nerfstudio style, camera-to-world,\n"
      "OpenGL axes, planar depth), DIR/images/*.png (8-bit sRGB) and DIR/depth/*.exr (float Z).\n"
      "Every run also writes DIR/render_log.json, the cost of each frame it rendered:\n"
      "{frames: [{frame, pass: full|pixels|depth, pixels, rays, seconds (render and write)}],\n"
      "totals: {frames, pixels, rays, seconds, by_pass}}; the entries of an earlier log in DIR\n"
      "for other frames or other passes are kept, so the passes of issue 18 (keyframes with\n"
      "--only-frames, --depth-only, --pixels) can share one log. Their files are best kept in\n"
      "separate DIRs: each run replaces DIR/transforms.json, and full and --pixels runs delete\n"
      "the images and depth of the frames they do not render (--depth-only deletes nothing).",
      "mmscene"};
  Options o;
  add_options(app, o);
  CLI11_PARSE(app, argc, argv);
  if (o.depth_only && !o.pixels_dir.empty()) {
    std::fprintf(stderr,
                 "mmscene: --depth-only and --pixels do not combine (the depth pass renders whole frames "
                 "without colour; --pixels renders colour for masked pixels)\n");
    return 2;
  }
  if (o.depth_only && o.sprite) {
    std::fprintf(stderr,
                 "mmscene: --depth-only and --sprite do not combine (a sprite is its RGBA image: without "
                 "it there is no alpha to say where the object is)\n");
    return 2;
  }
  return o.cameras_json.empty() ? render_path(o) : render_cameras(o);
}
