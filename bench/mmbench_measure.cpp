// mmbench's measurements of the codec: the floor pass, then synthesize on
// every in-between (and its stages one by one).
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/photo.hpp>
#include <opencv2/rgbd/depth.hpp>

#include "mm/core/block_bins.h"
#include "mm/core/synthesize.h"
#include "mm/encoder/arc_encoder.h"
#include "mmbench.h"

namespace mm::bench {
namespace {

// out[i] = (a[i] + b[i] + 1) >> 1: a plain loop the compiler vectorises, so
// it runs at memory speed.
void average_frames(const RgbImage& a, const RgbImage& b, RgbImage& out) {
  const std::uint8_t* __restrict pa = a.pixels.data();
  const std::uint8_t* __restrict pb = b.pixels.data();
  std::uint8_t* __restrict po = out.pixels.data();
  const std::size_t n = a.pixels.size();
  for (std::size_t i = 0; i < n; ++i) po[i] = std::uint8_t((unsigned(pa[i]) + unsigned(pb[i]) + 1u) >> 1);
}

struct Decoding {
  const enc::ArcEncoding& enc;
  const RgbImage* sources[2];
  std::vector<core::FrameParams> params;  // per in-between
};

void decode_all(const Decoding& d, const core::SynthesisOptions& opt, core::SynthesisScratch& scratch,
                std::vector<RgbImage>& out) {
  for (std::size_t k = 0; k < d.params.size(); ++k)
    core::synthesize(d.enc.face, d.sources, d.params[k], opt, scratch, out[k]);
}

// One mode and thread count; `one_thread` holds the 1-thread frames to
// compare the 2-thread ones with (the bytes must not depend on threads).
Measurement measure_decoding(const testing::MuseumArc& arc, const Decoding& d, core::Resampling mode,
                             int threads, int reps, std::vector<RgbImage>& one_thread) {
  core::SynthesisOptions opt;
  opt.resampling = mode;
  opt.threads = threads;
  core::SynthesisScratch scratch;
  const std::size_t n = d.params.size();
  std::vector<RgbImage> out(n);
  // The first pass sizes the scratch (a decoder in steady state does not
  // allocate) and gives the frames to score; only later passes are timed.
  const auto t1 = Clock::now();
  decode_all(d, opt, scratch, out);
  const double first_ms = ms_since(t1);
  Measurement m = measurement("mm", "", out[0], threads);
  m.mode = mode == core::Resampling::nearest ? "nearest" : "bilinear";
  for (std::size_t k = 0; k < n; ++k) m.error.add(analysis::psnr(out[k], arc.frames[k + 1].color));
  if (threads == 1)
    one_thread = out;
  else
    for (std::size_t k = 0; k < n; ++k) m.threads_differ |= out[k].pixels != one_thread[k].pixels;
  const Timing timing = median_timing(reps_within(first_ms, reps), [&] { decode_all(d, opt, scratch, out); });
  m.decode_ms = timing.wall_ms / double(n);
  m.cpu_ms = timing.cpu_ms / double(n);
  return m;
}

// synthesize()'s stages one by one, as it runs them: blocks placed and sorted
// into bands, then each band drawn and merged in turn ("draw" includes the
// placing), then the hole fill. Adds each stage's CPU time to t[0..3]; returns
// the uncovered pixels.
struct StageScratch {
  core::Canvas canvas;
  core::BlockBins bins;
  core::WorkerPool pool;  // one thread
  core::FillScratch fill;
  RgbImage out;
};

double time_stages(const Decoding& d, const core::FrameParams& p, core::Resampling mode, StageScratch& s,
                   double t[4]) {
  auto& [canvas, bins, pool, fill, out] = s;
  const std::span<const RgbImage* const> srcs(d.sources, 2);
  double c = thread_cpu_ms();
  canvas.reset(d.sources[0]->width, d.sources[0]->height, 2);
  t[0] += thread_cpu_ms() - c;
  c = thread_cpu_ms();
  bins.build(d.enc.face, srcs, p, mode, canvas, pool);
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
  return double(holes);
}

StageTimes measure_stages(const Decoding& d, core::Resampling mode, int reps) {
  StageTimes st;
  st.mode = mode == core::Resampling::nearest ? "nearest" : "bilinear";
  st.width = d.sources[0]->width;
  st.height = d.sources[0]->height;
  st.blocks = double(d.enc.face.blocks.size());
  std::vector<double> times[4];
  double uncovered = 0;
  StageScratch scratch;
  // Pass 0 sizes the buffers and is not kept, as in a decoder's steady state.
  for (int r = 0; r <= reps; ++r) {
    double t[4] = {0, 0, 0, 0};
    for (const core::FrameParams& p : d.params) {
      const double holes = time_stages(d, p, mode, scratch, t);
      if (r == 0) uncovered += holes;
    }
    for (int s = 0; r > 0 && s < 4; ++s) times[s].push_back(t[s] / double(d.params.size()));
  }
  st.reset_ms = median(times[0]);
  st.draw_ms = median(times[1]);
  st.merge_ms = median(times[2]);
  st.fill_ms = median(times[3]);
  st.hole_share = uncovered / (double(d.params.size()) * double(st.width) * double(st.height));
  return st;
}

}  // namespace

Floor measure_floor(const RgbImage& a, const RgbImage& b, int reps) {
  RgbImage out(a.width, a.height);  // sized here, so the timed runs do not allocate
  // 256 MB: several times any L3 this could run on.
  static std::vector<std::uint8_t> flush(std::size_t(256) << 20);
  unsigned checksum = 0;
  std::vector<double> cold, hot;
  for (int r = 0; r < reps; ++r) {
    for (std::size_t i = 0; i < flush.size(); i += 64) flush[i] = std::uint8_t(flush[i] + 1);
    auto t0 = Clock::now();
    average_frames(a, b, out);
    cold.push_back(ms_since(t0));
    t0 = Clock::now();
    average_frames(a, b, out);
    hot.push_back(ms_since(t0));
    checksum += out.pixels[out.pixels.size() / 2] + flush[std::size_t(r) * 64];
  }
  // Reading the output keeps the compiler from dropping the loops.
  if (checksum == 0xFFFFFFFFu) std::puts("");
  return {median(cold), median(hot)};
}

std::vector<Measurement> measure_codec(const testing::MuseumArc& arc, const std::string& path,
                                       double threshold, int reps, std::vector<std::uint32_t>& t,
                                       std::vector<StageTimes>& stages) {
  enc::ArcSettings settings;
  settings.threshold_px = threshold;
  settings.motion_model = kMotionModel;
  const auto t0 = Clock::now();
  const enc::ArcEncoding encoding = enc::encode_planar_arc(arc.a(), arc.b(), arc.inbetween(), settings);
  const double encode_ms = ms_since(t0);
  t = encoding.t;
  Decoding d{encoding, {&arc.frames.front().color, &arc.frames.back().color}, {}};
  for (std::size_t k = 0; k < encoding.t.size(); ++k)
    d.params.push_back(core::face_params(
        encoding.face, encoding.t[k],
        bs::uses_projective_params(encoding.face.motion_model) ? &encoding.projective[k] : nullptr));
  std::vector<Measurement> rows;
  for (const core::Resampling mode : {core::Resampling::nearest, core::Resampling::bilinear}) {
    std::vector<RgbImage> one_thread;
    for (const int threads : {1, 2}) {
      Measurement m = measure_decoding(arc, d, mode, threads, reps, one_thread);
      m.path = path;
      m.threshold = threshold;
      m.blocks_per_pixel = encoding.stats.blocks_per_pixel();
      m.motion_model = encoding.stats.motion_model;
      m.encode_ms = encode_ms;
      rows.push_back(std::move(m));
    }
    // Thread CPU time varies little from run to run, so a few runs do.
    stages.push_back(measure_stages(d, mode, std::min(reps, 3)));
    stages.back().path = path;
    stages.back().threshold = threshold;
  }
  return rows;
}

}  // namespace mm::bench
