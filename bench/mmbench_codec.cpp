#include "mmbench_codec.h"

#include <algorithm>

#include "mm/core/synthesize.h"
#include "mm/encoder/arc_encoder.h"
#include "mmbench_timing.h"

namespace mm::bench {
namespace {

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

}  // namespace

std::vector<Measurement> measure_codec(const testing::MuseumArc& arc, const std::string& path,
                                       double threshold, int reps, double floor_ms,
                                       std::vector<std::uint32_t>* t_out, std::vector<StageTimes>* stages) {
  enc::ArcSettings settings;
  settings.threshold_px = threshold;
  settings.motion_model = kMotionModel;
  const auto t0 = Clock::now();
  const enc::ArcEncoding encoding = enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), settings);
  const double encode_ms = ms_since(t0);
  if (t_out) *t_out = encoding.t;

  Decoding d{encoding, {&arc.frames.front().color, &arc.frames.back().color}, {}};
  const std::size_t n = encoding.t.size();
  for (std::size_t k = 0; k < n; ++k)
    d.params.push_back(core::face_params(
        encoding.face, encoding.t[k], encoding.face.motion_model == 1 ? &encoding.projective[k] : nullptr));

  std::vector<Measurement> rows;
  for (const core::Resampling mode : {core::Resampling::nearest, core::Resampling::bilinear}) {
    std::vector<RgbImage> one_thread;
    for (const int threads : {1, 2}) {
      core::SynthesisOptions opt;
      opt.resampling = mode;
      opt.threads = threads;
      core::SynthesisScratch scratch;
      std::vector<RgbImage> out(n);
      // The first pass sizes the scratch (a decoder in steady state does not
      // allocate) and gives the frames to score; only later passes are timed.
      const auto t1 = Clock::now();
      decode_all(d, opt, scratch, out);
      const double first_ms = ms_since(t1);
      Measurement m;
      m.method = "mm";
      m.path = path;
      m.width = arc.frames[0].color.width;
      m.height = arc.frames[0].color.height;
      m.threshold = threshold;
      m.mode = mode == core::Resampling::nearest ? "nearest" : "bilinear";
      m.threads = threads;
      m.blocks_per_pixel = encoding.stats.blocks_per_pixel();
      m.floor_ms = floor_ms;
      m.motion_model = encoding.stats.motion_model;
      m.encode_ms = encode_ms;
      for (std::size_t k = 0; k < n; ++k) m.error.add(out[k], arc.frames[k + 1].color);
      if (threads == 1)
        one_thread = out;
      else
        for (std::size_t k = 0; k < n; ++k) m.threads_differ |= out[k].pixels != one_thread[k].pixels;
      const Timing timing =
          median_timing(reps_within(first_ms, reps), [&] { decode_all(d, opt, scratch, out); });
      m.decode_ms = timing.wall_ms / double(n);
      m.cpu_ms = timing.cpu_ms / double(n);
      rows.push_back(std::move(m));
    }
    if (stages) {
      // Thread CPU time varies little from run to run, so a few runs do.
      StageTimes st = measure_stages(encoding, d.sources, d.params, mode, std::min(reps, 3));
      st.path = path;
      st.threshold = threshold;
      stages->push_back(std::move(st));
    }
  }
  return rows;
}

}  // namespace mm::bench
