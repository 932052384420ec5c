// mmbench: in-between decode time against error (issue 8). For each size
// and mmscene path it renders one arc in memory, encodes it at each quadtree
// threshold and times the decoder's synthesis of every in-between in both
// resampling modes on one and two threads; beside it, in the same run, a
// floor pass and three peers on the same frames. Then the goals, decoder
// peak memory and encoder speed. `mmbench --help` lists the options.
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <optional>

#include "mm/encoder/arc_encoder.h"
#include "mmbench_codec.h"
#include "mmbench_encoder_speed.h"
#include "mmbench_floor.h"
#include "mmbench_memory.h"
#include "mmbench_minterpolate.h"
#include "mmbench_options.h"
#include "mmbench_plot.h"
#include "mmbench_process.h"
#include "mmbench_report.h"
#include "mmbench_stages.h"
#include "mmbench_timing.h"
#include "mmbench_warpframe.h"
#include "mmbench_zbuffer.h"

namespace {

using namespace mm::bench;

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five;
  in >> one >> five;
  return one + " (1 min), " + five + " (5 min)";
}

FrameSize largest_size(const Options& o) {
  FrameSize best = o.sizes[0];
  for (const FrameSize& s : o.sizes)
    if (s.pixels() > best.pixels()) best = s;
  return best;
}

// Encoder speed is measured at 1280x720 when that size is run, else at the
// largest size run.
FrameSize encoder_speed_size(const Options& o) {
  for (const FrameSize& s : o.sizes)
    if (s.width == 1280 && s.height == 720) return s;
  return largest_size(o);
}

// Every row of one size and path.
std::vector<Measurement> measure_arc(const Options& o, const FrameSize& size, const std::string& path,
                                     const mm::testing::MuseumArc& arc, const TempDir& tmp,
                                     std::string& notes, std::vector<StageTimes>& stages) {
  std::vector<Measurement> rows;
  std::vector<std::uint32_t> t;
  for (const double thr : o.thresholds) {
    if (thr == 0 && o.threshold0_max_pixels >= 0 && size.pixels() > o.threshold0_max_pixels) {
      if (path == o.paths[0])
        notes += "  threshold 0 not encoded at " + size.text() +
                 " (about one block per pixel: at 1280x720 already ~14 s per arc to encode and ~0.1 s per "
                 "in-between to decode; --threshold0-all to include)\n";
      continue;
    }
    std::fprintf(stderr, "mmbench: %s %s: mm at %g px\n", size.text().c_str(), path.c_str(), thr);
    for (Measurement& m : measure_codec(arc, path, thr, o.reps, kNa, &t, &stages))
      rows.push_back(std::move(m));
  }
  if (!o.peers) return rows;
  if (t.empty()) {  // no threshold run here: the encoder's t alone
    mm::enc::ArcSettings s;
    s.threshold_px = 4;
    s.motion_model = kMotionModel;
    t = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), s).t;
  }
  std::fprintf(stderr, "mmbench: %s %s: peers\n", size.text().c_str(), path.c_str());
  rows.push_back(measure_zbuffer(arc, path, t, o.reps, kNa));
  rows.push_back(measure_warpframe(arc, path, o.reps, kNa));
  rows.push_back(measure_minterpolate(arc, path, tmp.path(), o.peer_reps, kNa));
  return rows;
}

int run(const Options& o) {
  const auto start = Clock::now();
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
      "mm rows: encode_arc with motion_model %d (auto); decode = mm::core::synthesize of every "
      "in-between, steady state (scratch\nreused); bilinear is the sub-pixel mode.\n",
      kMotionModel);
  TempDir tmp;
  const FrameSize speed_size = encoder_speed_size(o);
  std::optional<EncoderSpeed> speed;
  if (o.encoder_speed) speed.emplace(tmp.path(), std::max(3, o.peer_reps));
  std::vector<Measurement> rows;
  std::vector<StageTimes> stages;  // per threshold, mode and path
  std::string notes;
  for (const FrameSize& size : o.sizes) {
    std::vector<Floor> floors;
    const std::size_t first = rows.size();
    for (const std::string& path : o.paths) {
      const auto kind = mm::scene::parse_path_kind(path);
      if (!kind) {
        std::fprintf(stderr, "mmbench: unknown path '%s'\n", path.c_str());
        return 2;
      }
      std::fprintf(stderr, "mmbench: %s %s: rendering\n", size.text().c_str(), path.c_str());
      const mm::testing::MuseumArc arc =
          mm::testing::render_museum_arc(*kind, 60, 0, o.spacing, size.width, size.height);
      floors.push_back(measure_floor(arc.frames.front().color, arc.frames.back().color, o.floor_reps));
      for (Measurement& m : measure_arc(o, size, path, arc, tmp, notes, stages)) rows.push_back(std::move(m));
      if (speed && size.width == speed_size.width && size.height == speed_size.height) {
        std::fprintf(stderr, "mmbench: %s %s: encoder speed\n", size.text().c_str(), path.c_str());
        speed->add(arc);
      }
    }
    // One floor per size, the median of one measurement per path, so a
    // burst of load during one of them does not set it.
    std::vector<double> cold, hot;
    for (const Floor& f : floors) {
      cold.push_back(f.cold_ms);
      hot.push_back(f.hot_ms);
    }
    for (std::size_t i = first; i < rows.size(); ++i) {
      rows[i].floor_ms = median(cold);
      rows[i].floor_hot_ms = median(hot);
    }
    std::printf("floor at %s: %.3f ms from memory, %.3f ms in cache (per path:", size.text().c_str(),
                median(cold), median(hot));
    for (const Floor& f : floors) std::printf(" %.3f/%.3f", f.cold_ms, f.hot_ms);
    std::printf(")\n");
  }
  const std::vector<Measurement> combined = combine_paths(rows);
  print_table(rows, combined);
  if (!notes.empty()) std::printf("\nNot measured:\n%s", notes.c_str());
  print_pareto(combined);
  print_goals(combined);
  print_stages(stages);
  if (o.memory) report_decoder_memory(o, largest_size(o), tmp.path());
  if (speed) speed->report();
  if (!o.csv.empty()) {
    std::vector<Measurement> all = rows;
    all.insert(all.end(), combined.begin(), combined.end());
    write_csv(o.csv, all);
    std::printf("\nwrote %s (%zu rows: per path, then path \"all\")\n", o.csv.c_str(), all.size());
  }
  if (!o.png.empty()) {
    write_plot(o.png, combined);
    std::printf("wrote %s\n", o.png.c_str());
  }
  std::printf("mmbench: %.0f s; load average %s at the end\n", ms_since(start) / 1000,
              load_average().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int code = 0;
  const std::optional<Options> options = parse_options(argc, argv, code);
  if (!options) return code;
  try {
    return run(*options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmbench: %s\n", e.what());
    return 1;
  }
}
