// Views of arbitrary cameras inside a 2D lattice (issue 19: "interactive
// speed, measured"): mmscene's 5x3 grid, nodes two positions apart (6 nodes,
// 4 triangles), encoded with mmenc's lattice defaults; then
// mmdec_synthesize_camera for random cameras inside the lattice, with 1 and 2
// threads, against the floor (read two keyframes and write one frame, the
// caches flushed: mmbench's). Prints views per second and ms per view, and
// the free views' PSNR against renders at their cameras beside the lattice's
// coded in-betweens' (the same node spacing).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "mm/analysis/metrics.h"
#include "mm/encoder/lattice_encoder.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"
#include "mmbench.h"
#include "mmdec/mmdec.h"
#include "museum_lattice.h"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

MmdecCamera camera_of(const mm::Camera& c) {
  MmdecCamera m;
  m.fx = c.k.fx;
  m.fy = c.k.fy;
  m.cx = c.k.cx;
  m.cy = c.k.cy;
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 4; ++col) m.cam_to_world[4 * r + col] = c.cam_to_world[col][r];
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mm_view_bench: views of random cameras inside a 2D lattice (mmdec_synthesize_camera), per "
      "second, 1 and 2 threads, against the floor"};
  std::vector<std::string> sizes = {"640x360", "1920x1080"};
  int views = 30;
  app.add_option("--sizes", sizes, "WxH, comma-separated")->delimiter(',');
  app.add_option("--views", views, "random cameras timed per size and thread count");
  CLI11_PARSE(app, argc, argv);
  constexpr int cols = 5, rows = 3;
  std::printf(
      "size,threads,views,ms_per_view,views_per_s,floor_ms,x_floor,free_view_db,coded_inbetween_db\n");
  for (const std::string& size : sizes) {
    int w = 0, h = 0;
    if (std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2) return 2;
    const mm::testing::MuseumLattice l = mm::testing::render_museum_lattice(cols, rows, w, h);
    const auto& poses = l.poses;
    const auto& cams = l.cameras;
    const auto& frames = l.frames;
    mm::enc::LatticeSettings settings;
    mm::enc::LatticeStats stats;
    const std::vector<std::uint8_t> bytes = mm::enc::encode_lattice(l.source(), settings, stats);
    const mm::bench::Floor floor = mm::bench::measure_floor(frames[0].color, frames[2].color, 15);
    // Random centres inside the lattice's rectangle of nodes (cols 0..4,
    // rows 0..2), with frame 0's orientation and intrinsics.
    const glm::dvec3 origin(cams[0].cam_to_world[3]),
        step_col = glm::dvec3(cams[1].cam_to_world[3]) - origin,
        step_row = glm::dvec3(cams[cols].cam_to_world[3]) - origin;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, cols - 1), v(0, rows - 1);
    std::vector<MmdecCamera> views_at;
    std::vector<mm::Camera> view_cams;
    for (int i = 0; i < views; ++i) {
      mm::Camera c = cams[0];
      c.cam_to_world[3] = glm::dvec4(origin + u(rng) * step_col + v(rng) * step_row, 1.0);
      views_at.push_back(camera_of(c));
      view_cams.push_back(c);
    }
    // Quality: the free views against renders at their cameras, and the
    // lattice's coded in-betweens (the grid positions between nodes, the
    // same node spacing) against theirs; squared error summed over frames.
    mm::analysis::PsnrAccumulator free_views, coded;
    {
      MmdecSettings ds;
      mmdec_default_settings(&ds);
      MmdecContext* ctx = nullptr;
      if (mmdec_open(&ctx, bytes.data(), bytes.size(), &ds) != 0) return 1;
      const auto image_of = [](const MmdecPicture& p) {
        mm::RgbImage img(int(p.width), int(p.height));
        for (std::uint32_t y = 0; y < p.height; ++y)
          std::copy_n(p.data + std::ptrdiff_t(y) * p.stride, std::size_t(p.width) * 3,
                      img.pixels.data() + std::size_t(y) * p.width * 3);
        return img;
      };
      for (std::size_t i = 0; i < view_cams.size(); ++i) {
        MmdecPicture p;
        if (mmdec_synthesize_camera(ctx, &views_at[i], &p, nullptr) != 0) return 1;
        free_views.add(
            mm::analysis::psnr(image_of(p), mm::scene::render_museum(view_cams[i], {w, h, 1, 0}).color));
        mmdec_picture_unref(&p);
      }
      for (std::uint32_t f = 0; f < frames.size(); ++f) {
        if (poses[f].lattice_col % 2 == 0 && poses[f].lattice_row % 2 == 0) continue;  // a node
        MmdecPicture p;
        if (mmdec_decode_frame(ctx, f, &p) != 0) return 1;
        coded.add(mm::analysis::psnr(image_of(p), frames[f].color));
        mmdec_picture_unref(&p);
      }
      mmdec_close(&ctx);
    }
    for (int threads : {1, 2}) {
      MmdecSettings ds;
      mmdec_default_settings(&ds);
      ds.n_threads = threads;
      MmdecContext* ctx = nullptr;
      if (mmdec_open(&ctx, bytes.data(), bytes.size(), &ds) != 0) return 1;
      std::vector<double> ms;
      for (int pass = 0; pass < 2; ++pass)  // the first pass decodes the keyframes into the cache
        for (const MmdecCamera& cam : views_at) {
          MmdecPicture p;
          const auto t0 = std::chrono::steady_clock::now();
          if (mmdec_synthesize_camera(ctx, &cam, &p, nullptr) != 0) {
            std::fprintf(stderr, "mm_view_bench: %s\n", mmdec_last_error(ctx));
            return 1;
          }
          const double t =
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
          mmdec_picture_unref(&p);
          if (pass == 1) ms.push_back(t);
        }
      mmdec_close(&ctx);
      const double m = median(ms);
      std::printf("%s,%d,%d,%.3f,%.1f,%.3f,%.1f,%.2f,%.2f\n", size.c_str(), threads, views, m, 1000.0 / m,
                  floor.cold_ms, m / floor.cold_ms, free_views.total().rgb, coded.total().rgb);
      std::fflush(stdout);
    }
  }
  return 0;
}
