// mmscene: renders the built-in museum scene along a camera path, writing the
// input format mmenc reads (transforms.json + PNG colour + EXR depth).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "common/cli_util.h"
#include "input/sequence_reader.h"
#include "scene_writer/scene_writer.h"

namespace {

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
  bool sky = false, sprite = false, glossy = false, only_frames = false;
};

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
  if (!o.pixels_dir.empty())
    for (std::size_t i = 0; i < report.rendered.size(); ++i)
      if (report.rendered[i])
        std::printf("mmscene: frame %zu: %llu pixels, %llu rays\n", i,
                    static_cast<unsigned long long>(report.masked_pixels[i]),
                    static_cast<unsigned long long>(report.rays[i]));
  if (!o.pixels_dir.empty() || o.only_frames)
    std::printf("mmscene: rendered %d of %zu frames, %llu rays cast in total\n", report.frames_rendered,
                report.rendered.size(), static_cast<unsigned long long>(report.total_rays));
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
  mm::scene::SubsetReport report;
  try {
    report = mm::scene::write_cameras(
        o.out_dir, cameras, {w, h, o.supersample, o.threads, o.sky, o.sprite, o.glossy},
        [&](int done, int total) { bar.update(done, total); }, subset);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmscene: %s\n", e.what());
    return 1;
  }
  print_report(o, report);
  std::printf("mmscene: %zu cameras of %s at %dx%d (supersample %d) -> %s/transforms.json\n", cameras.size(),
              o.cameras_json.c_str(), w, h, o.supersample, o.out_dir.c_str());
  return 0;
}

// A camera path.
int render_path(const Options& o) {
  mm::scene::SequenceSettings settings;
  if (!path_settings(o, settings)) return 2;
  if (!parse_subset(o, settings.frames, settings.subset)) return 2;
  mm::cli::Progress bar("mmscene", isatty(STDERR_FILENO) != 0);
  const auto start = std::chrono::steady_clock::now();
  mm::scene::SubsetReport report;
  try {
    report =
        mm::scene::write_sequence(o.out_dir, settings, [&](int done, int total) { bar.update(done, total); });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmscene: %s\n", e.what());
    return 1;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  print_report(o, report);
  std::printf(
      "mmscene: %s path, %d frames at %dx%d (supersample %d) -> %s/transforms.json in %.2f s (%.1f "
      "ms/frame)\n",
      o.path_name.c_str(), settings.frames, settings.render.width, settings.render.height, o.supersample,
      o.out_dir.c_str(), seconds, 1000.0 * seconds / settings.frames);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mmscene: render the built-in museum scene (deterministic ray caster, diffuse shading;\n"
      "--glossy adds highlights on the spheres)\n"
      "along a camera path. Writes DIR/transforms.json (nerfstudio style, camera-to-world,\n"
      "OpenGL axes, planar depth), DIR/images/*.png (8-bit sRGB) and DIR/depth/*.exr (float Z).",
      "mmscene"};
  Options o;
  add_options(app, o);
  CLI11_PARSE(app, argc, argv);
  return o.cameras_json.empty() ? render_path(o) : render_cameras(o);
}
