#include "mmbench_stages.h"

#include <cstdio>

#include "mm/core/block_bins.h"
#include "mm/core/synthesize.h"
#include "mmbench_timing.h"

namespace mm::bench {
namespace {

// CPU time of this thread: the stages run on it alone, and a neighbour's
// load on the machine does not inflate it.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

}  // namespace

StageTimes measure_stages(const enc::ArcEncoding& encoding, const RgbImage* const sources[2],
                          const std::vector<core::FrameParams>& params, core::Resampling mode, int reps) {
  StageTimes st;
  st.mode = mode == core::Resampling::nearest ? "nearest" : "bilinear";
  st.width = sources[0]->width;
  st.height = sources[0]->height;
  st.blocks = encoding.face.blocks.size();
  const std::span<const RgbImage* const> srcs(sources, 2);
  core::Canvas canvas;
  core::BlockBins bins;
  core::WorkerPool pool;  // one thread
  core::FillScratch fill;
  RgbImage out;
  std::vector<double> reset, draw, merge, holes_fill;
  double uncovered = 0;
  // Pass 0 sizes the buffers and is not kept, as in a decoder's steady state.
  for (int r = 0; r <= reps; ++r) {
    double t[4] = {0, 0, 0, 0};
    for (const core::FrameParams& p : params) {
      double c = thread_cpu_ms();
      canvas.reset(st.width, st.height, 2);
      t[0] += thread_cpu_ms() - c;
      // As synthesize() does it: placed and sorted into bands, then each
      // band drawn and merged in turn; "draw" includes the placing.
      c = thread_cpu_ms();
      bins.build(encoding.face, srcs, p, mode, canvas, pool);
      t[1] += thread_cpu_ms() - c;
      const std::uint32_t weights[3] = {p.sources[0].weight, p.sources[1].weight, 0};
      canvas.prepare_output(out);
      std::size_t holes = 0;
      for (int band = 0; band < bins.bands(); ++band) {
        c = thread_cpu_ms();
        bins.draw_band(band, srcs, canvas);
        const double drawn = thread_cpu_ms();
        holes += canvas.resolve_rows(weights, out, bins.band_top(band), bins.band_bottom(band));
        t[1] += drawn - c;
        t[2] += thread_cpu_ms() - drawn;
      }
      c = thread_cpu_ms();
      if (holes > 0) core::fill_holes(out, canvas.coverage(), canvas.labels(), fill);
      t[3] += thread_cpu_ms() - c;
      if (r == 0) uncovered += double(holes);
    }
    if (r == 0) continue;
    const double n = double(params.size());
    reset.push_back(t[0] / n);
    draw.push_back(t[1] / n);
    merge.push_back(t[2] / n);
    holes_fill.push_back(t[3] / n);
  }
  st.reset_ms = median(reset);
  st.draw_ms = median(draw);
  st.merge_ms = median(merge);
  st.fill_ms = median(holes_fill);
  st.hole_share = uncovered / (double(params.size()) * double(st.width) * double(st.height));
  return st;
}

namespace {

void print_stage(const StageTimes& s, const char* path) {
  const double total = s.total_ms();
  std::printf(
      "  %-6s %-9s %-8s %4g %8zu %6.2f%% %8.3f %8.3f (%2.0f%%) %8.3f (%2.0f%%) %8.3f (%2.0f%%) %8.3f\n", path,
      (std::to_string(s.width) + "x" + std::to_string(s.height)).c_str(), s.mode.c_str(), s.threshold,
      s.blocks, 100 * s.hole_share, s.reset_ms, s.draw_ms, 100 * s.draw_ms / total, s.merge_ms,
      100 * s.merge_ms / total, s.fill_ms, 100 * s.fill_ms / total, total);
}

}  // namespace

void print_stages(const std::vector<StageTimes>& stages) {
  if (stages.empty()) return;
  std::printf(
      "\nDecoder stages, one thread, CPU time per in-between (ms; share of the total), paths combined "
      "(mean), then per path\n");
  std::printf("  %-6s %-9s %-8s %4s %8s %7s %8s %14s %14s %14s %8s\n", "path", "size", "mode", "thr",
              "blocks", "holes", "clear", "draw", "merge", "fill", "total");
  std::vector<StageTimes> combined;
  std::vector<int> counts;
  for (const StageTimes& s : stages) {
    std::size_t k = 0;
    while (k < combined.size() && !(combined[k].width == s.width && combined[k].height == s.height &&
                                    combined[k].mode == s.mode && combined[k].threshold == s.threshold))
      ++k;
    if (k == combined.size()) {
      combined.push_back(s);
      combined[k] = StageTimes{"all", s.mode, s.width, s.height, s.threshold, 0, 0, 0, 0, 0, 0};
      counts.push_back(0);
    }
    StageTimes& c = combined[k];
    c.blocks += s.blocks;
    c.hole_share += s.hole_share;
    c.reset_ms += s.reset_ms;
    c.draw_ms += s.draw_ms;
    c.merge_ms += s.merge_ms;
    c.fill_ms += s.fill_ms;
    ++counts[k];
  }
  for (std::size_t k = 0; k < combined.size(); ++k) {
    StageTimes& c = combined[k];
    const double n = counts[k];
    c.blocks = std::size_t(double(c.blocks) / n);
    c.hole_share /= n;
    c.reset_ms /= n;
    c.draw_ms /= n;
    c.merge_ms /= n;
    c.fill_ms /= n;
    print_stage(c, "all");
  }
  for (const StageTimes& s : stages) print_stage(s, s.path.c_str());
}

}  // namespace mm::bench
