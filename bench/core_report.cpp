// Prints what the codec's core does on mmscene paths: blocks-to-pixels
// ratios, in-between PSNR for each decoder mode against the references, and
// decode time against the per-pixel Z-buffer warp, all measured in one run.
//   mm_core_report [WIDTHxHEIGHT] [spacing] [paths...]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "mm/core/synthesize.h"
#include "mm/encoder/arc_encoder.h"
#include "mm/encoder/metrics.h"
#include "mm/encoder/reference.h"
#include "museum_arc.h"

namespace {

using Clock = std::chrono::steady_clock;

template <class F>
double median_ms(F&& f, int reps) {
  std::vector<double> times;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    f();
    times.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int width = 640, height = 360, spacing = 8;
  if (argc > 1) std::sscanf(argv[1], "%dx%d", &width, &height);
  if (argc > 2) spacing = std::atoi(argv[2]);
  std::vector<std::string> paths = {"slide", "orbit", "dolly", "pan", "walk"};
  if (argc > 3) paths.assign(argv + 3, argv + argc);

  std::printf("%dx%d, keyframes %d frames apart (frames 0 and %d of a 60-frame path)\n", width, height,
              spacing, spacing);
  std::printf("%-6s %3s %5s %9s %6s %8s %8s %8s %8s %8s %8s %8s %8s %9s\n", "path", "mod", "thr", "px/block",
              "quad", "nearest", "bilin", "exact", "zbuf", "repeat", "dec_ms", "zbuf_ms", "speedup",
              "prio_viol");
  for (const std::string& name : paths) {
    const auto kind = mm::scene::parse_path_kind(name);
    if (!kind) return 2;
    const mm::testing::MuseumArc arc = mm::testing::render_museum_arc(*kind, 60, 0, spacing, width, height);
    mm::enc::MorphMap ab, ba;
    mm::enc::morph_maps(arc.a(), arc.b(), ab, ba);
    for (const auto& [thr, model] :
         {std::pair{1.0, 0}, std::pair{2.0, 0}, std::pair{1.0, 1}, std::pair{2.0, 1}}) {
      mm::enc::ArcSettings settings;
      settings.threshold_px = thr;
      settings.motion_model = model;
      const mm::enc::ArcEncoding enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), settings);
      const mm::RgbImage* sources[2] = {&arc.frames.front().color, &arc.frames.back().color};
      mm::enc::PsnrAccumulator nearest, bilinear, exact, zbuf, repeat;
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
        nearest.add(mm::enc::psnr(out, truth));
        opt.resampling = mm::core::Resampling::bilinear;
        mm::core::synthesize(enc.face, sources, params, opt, scratch, out);
        bilinear.add(mm::enc::psnr(out, truth));
        exact.add(mm::enc::psnr(
            mm::enc::exact_reprojection(arc.a(), arc.b(), arc.cameras[std::size_t(k)], t).image, truth));
        mm::enc::ReferenceResult zr;
        zbuf_ms += median_ms([&] { zr = mm::enc::zbuffer_warp(*sources[0], ab, *sources[1], ba, t); }, 5);
        zbuf.add(mm::enc::psnr(zr.image, truth));
        repeat.add(mm::enc::psnr(k * 2 <= spacing ? *sources[0] : *sources[1], truth));
      }
      const int n = spacing - 1;
      std::printf("%-6s %3d %5.1f %9.1f %6zu %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %7.1fx %9zu\n",
                  name.c_str(), model, thr, 1.0 / enc.stats.blocks_per_pixel(), enc.stats.quadratic_blocks,
                  nearest.total().rgb, bilinear.total().rgb, exact.total().rgb, zbuf.total().rgb,
                  repeat.total().rgb, dec_ms / n, zbuf_ms / n, zbuf_ms / dec_ms,
                  enc.stats.priority_violations);
    }
  }
  return 0;
}
