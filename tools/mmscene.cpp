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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mmscene: render the built-in museum scene (deterministic ray caster, diffuse shading;\n"
      "--glossy adds highlights on the spheres)\n"
      "along a camera path. Writes DIR/transforms.json (nerfstudio style, camera-to-world,\n"
      "OpenGL axes, planar depth), DIR/images/*.png (8-bit sRGB) and DIR/depth/*.exr (float Z).",
      "mmscene"};
  std::string path_name = "orbit", size_text = "640x360", grid_text, out_dir;
  int frames = 60, supersample = 1, threads = 0;
  app.add_option("--path", path_name, "Camera path: slide, orbit, dolly, pan, walk, static, grid")
      ->capture_default_str();
  app.add_option("--frames", frames, "Number of frames (grid: cols*rows)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--size", size_text, "Frame size WxH")->capture_default_str();
  app.add_option("--supersample", supersample,
                 "K: K x K colour samples per pixel, box-filtered (depth stays at the pixel centre)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  app.add_option("--grid", grid_text,
                 "Lattice COLSxROWS for --path grid (default: most square for --frames)");
  app.add_option("--threads", threads, "Render threads (0: all cores)")->capture_default_str();
  bool sky = false;
  app.add_flag("--sky", sky, "Open the ceiling: sky at infinity (depth +inf in the EXR) above the walls");
  bool sprite = false;
  app.add_flag("--sprite", sprite,
               "Render only the checker ball on its pedestal, as a sprite: RGBA PNGs, alpha 0 (and depth "
               "+inf) where the object is not; encode with mmenc --alpha");
  std::string cameras_json;
  app.add_option(
      "--cameras", cameras_json,
      "Render exactly the cameras of a transforms.json-style FILE (pose and intrinsics, w and h; no "
      "images needed) instead of a path, e.g. to check mmdec --camera against the truth");
  bool glossy = false;
  app.add_flag("--glossy", glossy,
               "A view-dependent material: a glossy (Blinn-Phong) highlight on the spheres, so their colour "
               "depends on the viewpoint (depth unchanged)");
  std::string only_frames_text;
  CLI::Option* only_frames_opt = app.add_option("--only-frames", only_frames_text,
                 "Render and write only these frames, e.g. 0,8,16 or 0-4,9 (issue 18's --frames LIST; --frames "
                 "is the count). transforms.json still lists every frame; the others are cameras only, with no "
                 "file_path or depth_file_path");
  std::string pixels_dir;
  app.add_option("--pixels", pixels_dir,
                 "MASKDIR: render frame i only if MASKDIR/frame_NNNNN.png exists (8-bit grey, the frame size, "
                 "255 = render this pixel), and only its masked pixels: RGBA PNGs with alpha 0 (colour 0, "
                 "depth +inf) elsewhere. Prints the primary rays cast per frame and in total");
  app.add_option("-o,--output", out_dir, "Output directory (created if missing)")->required();
  CLI11_PARSE(app, argc, argv);

  const auto kind = mm::scene::parse_path_kind(path_name);
  if (!kind) {
    std::fprintf(stderr, "mmscene: unknown --path '%s' (slide, orbit, dolly, pan, walk, static, grid)\n",
                 path_name.c_str());
    return 2;
  }
  const auto size = mm::cli::parse_size(size_text, 16384);
  if (!size) {
    std::fprintf(stderr, "mmscene: --size '%s' is not WxH with 1 <= W,H <= 16384\n", size_text.c_str());
    return 2;
  }
  mm::scene::SequenceSettings settings;
  settings.path = *kind;
  settings.frames = frames;
  settings.render = {size->a, size->b, supersample, threads, sky, sprite, glossy};
  if (*kind == mm::scene::PathKind::grid) {
    if (!grid_text.empty()) {
      const auto g = mm::cli::parse_size(grid_text, 4096);
      if (!g) {
        std::fprintf(stderr, "mmscene: --grid '%s' is not COLSxROWS\n", grid_text.c_str());
        return 2;
      }
      settings.lattice = {g->a, g->b};
      settings.frames = g->a * g->b;
    } else {
      settings.lattice = square_lattice(frames);
    }
  } else if (!grid_text.empty()) {
    std::fprintf(stderr, "mmscene: --grid applies only to --path grid\n");
    return 2;
  }

  // --only-frames and --pixels, checked against the frame count.
  mm::scene::FrameSubset subset;
  mm::scene::SubsetReport report;
  const auto parse_subset = [&](int frame_count) {
    if (only_frames_opt->count() > 0) {
      std::string error;
      subset.only_frames = mm::scene::parse_frame_list(only_frames_text, frame_count, error);
      if (!subset.only_frames) {
        std::fprintf(stderr, "mmscene: --only-frames '%s': %s (%d frames: 0-%d)\n", only_frames_text.c_str(),
                     error.c_str(), frame_count, frame_count - 1);
        return false;
      }
    }
    if (!pixels_dir.empty()) {
      if (!std::filesystem::is_directory(pixels_dir)) {
        std::fprintf(stderr, "mmscene: --pixels '%s' is not a directory\n", pixels_dir.c_str());
        return false;
      }
      subset.pixel_masks = pixels_dir;
    }
    return true;
  };
  // Per frame and in total, for --pixels (and the total for --only-frames).
  const auto print_report = [&] {
    if (!pixels_dir.empty()) {
      for (std::size_t i = 0; i < report.rendered.size(); ++i)
        if (report.rendered[i])
          std::printf("mmscene: frame %zu: %llu pixels, %llu rays\n", i,
                      static_cast<unsigned long long>(report.masked_pixels[i]),
                      static_cast<unsigned long long>(report.rays[i]));
    }
    if (!pixels_dir.empty() || subset.only_frames)
      std::printf("mmscene: rendered %d of %zu frames, %llu rays cast in total\n", report.frames_rendered,
                  report.rendered.size(), static_cast<unsigned long long>(report.total_rays));
  };

  if (!cameras_json.empty()) {
    std::vector<mm::Camera> cameras;
    int w = 0, h = 0;
    try {
      const mm::input::SequenceInfo seq = mm::input::read_cameras(cameras_json);
      for (const auto& f : seq.frames) cameras.push_back(f.camera);
      w = seq.width;
      h = seq.height;
    } catch (const mm::input::InputError& e) {
      std::fprintf(stderr, "mmscene: %s\n", e.what());
      return 2;
    }
    mm::cli::Progress bar("mmscene", isatty(STDERR_FILENO) != 0);
    try {
      if (!parse_subset(int(cameras.size()))) return 2;
      report = mm::scene::write_cameras(out_dir, cameras, {w, h, supersample, threads, sky, sprite, glossy},
                                        [&](int done, int total) { bar.update(done, total); }, subset);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mmscene: %s\n", e.what());
      return 1;
    }
    print_report();
    std::printf("mmscene: %zu cameras of %s at %dx%d (supersample %d) -> %s/transforms.json\n",
                cameras.size(), cameras_json.c_str(), w, h, supersample, out_dir.c_str());
    return 0;
  }
  if (!parse_subset(settings.frames)) return 2;
  settings.subset = subset;
  mm::cli::Progress bar("mmscene", isatty(STDERR_FILENO) != 0);
  const auto start = std::chrono::steady_clock::now();
  try {
    report = mm::scene::write_sequence(out_dir, settings, [&](int done, int total) { bar.update(done, total); });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmscene: %s\n", e.what());
    return 1;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  print_report();
  std::printf(
      "mmscene: %s path, %d frames at %dx%d (supersample %d) -> %s/transforms.json in %.2f s (%.1f "
      "ms/frame)\n",
      path_name.c_str(), settings.frames, size->a, size->b, supersample, out_dir.c_str(), seconds,
      1000.0 * seconds / settings.frames);
  return 0;
}
