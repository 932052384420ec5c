// Prints what the codec's core does on mmscene paths: blocks-to-pixels
// ratios, in-between PSNR for each decoder mode against the references, and
// decode time against the per-pixel Z-buffer warp, all measured in one run.
//   mm_core_report [WIDTHxHEIGHT] [spacing] [paths...]
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "bench_common.h"
#include "mm/analysis/metrics.h"
#include "mm/analysis/reference.h"
#include "mm/core/synthesize.h"
#include "mm/encoder/arc_encoder.h"
#include "museum_arc.h"

namespace {

double median_ms(auto&& f, int reps) {
  return mm::bench::median_timing(reps, f).wall_ms;
}

// One row: the arc encoded at this threshold and motion model.
void print_row(const std::string& name, const mm::testing::MuseumArc& arc, const mm::analysis::MorphMap& ab,
               const mm::analysis::MorphMap& ba, double thr, int model, int spacing) {
  mm::enc::ArcSettings settings;
  settings.threshold_px = thr;
  settings.motion_model = model;
  const mm::enc::ArcEncoding enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), settings);
  const mm::RgbImage* sources[2] = {&arc.frames.front().color, &arc.frames.back().color};
  mm::analysis::PsnrAccumulator nearest, bilinear, exact, zbuf, repeat;
  mm::core::SynthesisScratch scratch;
  double dec_ms = 0, zbuf_ms = 0;
  for (int k = 1; k < spacing; ++k) {
    const mm::RgbImage& truth = arc.frames[std::size_t(k)].color;
    const std::uint32_t t = enc.t[std::size_t(k - 1)];
    const mm::core::FrameParams params =
        mm::core::face_params(enc.face, t, model == 1 ? &enc.projective[std::size_t(k - 1)] : nullptr);
    mm::RgbImage out;
    mm::core::SynthesisOptions opt;
    dec_ms += median_ms([&] { mm::core::synthesize(enc.face, sources, params, opt, scratch, out); }, 5);
    nearest.add(mm::analysis::psnr(out, truth));
    opt.resampling = mm::core::Resampling::bilinear;
    mm::core::synthesize(enc.face, sources, params, opt, scratch, out);
    bilinear.add(mm::analysis::psnr(out, truth));
    exact.add(mm::analysis::psnr(
        mm::analysis::exact_reprojection(arc.a(), arc.b(), arc.cameras[std::size_t(k)], t).image, truth));
    mm::analysis::ReferenceResult zr;
    zbuf_ms += median_ms([&] { zr = mm::analysis::zbuffer_warp(*sources[0], ab, *sources[1], ba, t); }, 5);
    zbuf.add(mm::analysis::psnr(zr.image, truth));
    repeat.add(mm::analysis::psnr(k * 2 <= spacing ? *sources[0] : *sources[1], truth));
  }
  const int n = spacing - 1;
  std::printf("%-6s %3d %5.1f %9.1f %6zu %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %7.1fx %9zu\n",
              name.c_str(), model, thr, 1.0 / enc.stats.blocks_per_pixel(), enc.stats.quadratic_blocks,
              nearest.total().rgb, bilinear.total().rgb, exact.total().rgb, zbuf.total().rgb,
              repeat.total().rgb, dec_ms / n, zbuf_ms / n, zbuf_ms / dec_ms, enc.stats.priority_violations);
}

}  // namespace

int main(int argc, char** argv) {
  std::string size = "640x360";
  int width = 0, height = 0, spacing = 8;
  std::vector<std::string> paths = {"slide", "orbit", "dolly", "pan", "walk"};
  CLI::App app{"mm_core_report: blocks per pixel, in-between PSNR per decoder mode and decode time"};
  app.add_option("size", size, "Frame size WxH")->capture_default_str();
  app.add_option("spacing", spacing, "Keyframe spacing (of a 60-frame path)")->capture_default_str();
  app.add_option("paths", paths, "mmscene paths")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (!mm::bench::parse_size(size, width, height)) return 2;
  std::printf("%dx%d, keyframes %d frames apart (frames 0 and %d of a 60-frame path)\n", width, height,
              spacing, spacing);
  std::printf("%-6s %3s %5s %9s %6s %8s %8s %8s %8s %8s %8s %8s %8s %9s\n", "path", "mod", "thr", "px/block",
              "quad", "nearest", "bilin", "exact", "zbuf", "repeat", "dec_ms", "zbuf_ms", "speedup",
              "prio_viol");
  for (const std::string& name : paths) {
    const auto kind = mm::scene::parse_path_kind(name);
    if (!kind) return 2;
    const mm::testing::MuseumArc arc = mm::testing::render_museum_arc(*kind, 60, 0, spacing, width, height);
    mm::analysis::MorphMap ab, ba;
    mm::analysis::morph_maps(arc.a(), arc.b(), ab, ba);
    for (const auto& [thr, model] :
         {std::pair{1.0, 0}, std::pair{2.0, 0}, std::pair{1.0, 1}, std::pair{2.0, 1}}) {
      print_row(name, arc, ab, ba, thr, model, spacing);
    }
  }
  return 0;
}
