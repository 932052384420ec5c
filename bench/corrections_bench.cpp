// What bitstream 2.2's corrections cost the decoder: a predicted keyframe
// (keyframe_codec 2, spec.md 5.6.3) and a frame residual (RESD, spec.md 3.7.2
// and 5.9), timed beside what they replace and against the floor.
//
// One mmscene path (--frames frames of a --path-frames path, supersample 1)
// is encoded twice by encode_sequence with fixed keyframes every --keyint
// frames and lossy (AV1) keyframes: stream A with frame residuals (the
// default), stream B without; predicted keyframes as the encoder chooses
// (intra_every 8). Then, per thread count, with a fresh decoder context for
// every timed decode (mmdec_open on memory):
//   intra keyframe      frame 0 (node 0), nothing decoded before;
//   predicted keyframe  node 1's frame, node 0 (its reference) decoded first,
//                       untimed: the prediction, the AV1 residual, the add;
//   in-between + resid  a face frame of stream A whose record has
//                       kFrameResidual, its two nodes decoded first, untimed
//                       (the face's block list and geometry are read in the
//                       timed call, as for the first in-between of an arc);
//   in-between, synth   the same frame of stream B (synthesis alone);
//   floor               mmbench's: out[i] = (a[i] + b[i] + 1) >> 1 over
//                       keyframes 0 and keyint, caches flushed (measure_floor);
// and the two in-betweens once more with another in-between of the same face
// decoded first, untimed (the face cached, as when playing in order). Each is
// the median of --reps decodes, the cases interleaved rep by rep so a burst
// of load falls on all of them. It asserts nothing; it prints figures.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "bench_common.h"
#include "mm/analysis/metrics.h"
#include "mm/bitstream/predicted_keyframe.h"
#include "mm/bitstream/stream.h"
#include "mm/encoder/sequence_encoder.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"
#include "mmbench.h"
#include "mmdec/mmdec.h"

namespace {

using mm::bench::Clock;
using mm::bench::median;
using mm::bench::ms_since;

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five;
  in >> one >> five;
  return one + " (1 min), " + five + " (5 min)";
}

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "mm_corrections_bench: %s\n", what.c_str());
  std::exit(1);
}

mm::RgbImage image_of(const MmdecPicture& p) {
  mm::RgbImage img(int(p.width), int(p.height));
  for (std::uint32_t y = 0; y < p.height; ++y)
    std::copy_n(p.data + std::ptrdiff_t(y) * p.stride, std::size_t(p.width) * 3,
                img.pixels.data() + std::size_t(y) * p.width * 3);
  return img;
}

MmdecContext* open(const std::vector<std::uint8_t>& bytes, int threads) {
  MmdecSettings s;
  mmdec_default_settings(&s);
  s.n_threads = threads;
  MmdecContext* c = nullptr;
  if (mmdec_open(&c, bytes.data(), bytes.size(), &s) != 0)
    fail(std::string("mmdec_open: ") + (c ? mmdec_last_error(c) : "failed"));
  return c;
}

void decode(MmdecContext* c, std::uint32_t frame, MmdecPicture& p) {
  if (mmdec_decode_frame(c, frame, &p) != 0)
    fail("frame " + std::to_string(frame) + ": " + mmdec_last_error(c));
}

// A fresh context: `before` decoded untimed, then `frame` timed (ms).
double time_decode(const std::vector<std::uint8_t>& bytes, int threads,
                   const std::vector<std::uint32_t>& before, std::uint32_t frame) {
  MmdecContext* c = open(bytes, threads);
  MmdecPicture p;
  for (const std::uint32_t f : before) {
    decode(c, f, p);
    mmdec_picture_unref(&p);
  }
  const auto t0 = Clock::now();
  decode(c, frame, p);
  const double ms = ms_since(t0);
  mmdec_picture_unref(&p);
  mmdec_close(&c);
  return ms;
}

// Frame `frame` decoded alone (1 thread), for its PSNR.
mm::RgbImage decoded(const std::vector<std::uint8_t>& bytes, std::uint32_t frame) {
  MmdecContext* c = open(bytes, 1);
  MmdecPicture p;
  decode(c, frame, p);
  mm::RgbImage img = image_of(p);
  mmdec_picture_unref(&p);
  mmdec_close(&c);
  return img;
}

struct Case {
  std::string id, name;
  const std::vector<std::uint8_t>* stream;
  std::vector<std::uint32_t> before;
  std::uint32_t frame;
};

struct Scanned {
  mm::bs::StreamMap map;
  std::vector<mm::bs::Node> nodes;
};

Scanned scan(const std::vector<std::uint8_t>& bytes, const char* which) {
  Scanned s;
  std::string error;
  if (!mm::bs::scan_stream(bytes.data(), bytes.size(), s.map, error))
    fail(std::string("stream ") + which + ": " + error);
  for (std::size_t i = 0; i < s.map.nodes.size(); ++i) {
    mm::bs::Node n;
    if (!mm::bs::read_node(s.map.nodes[i], n, error, s.map.header.alpha))
      fail(std::string("stream ") + which + ": " + error);
    s.nodes.push_back(std::move(n));
  }
  return s;
}

const char* codec_name(std::uint8_t codec) {
  switch (codec) {
    case 0: return "lossless";
    case 1: return "AV1 intra";
    case mm::bs::kKeyframePredicted: return "predicted";
    default: return "?";
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mm_corrections_bench: decode time of an intra keyframe, a predicted keyframe, an in-between with "
      "a frame residual and the same without, against the floor (bitstream 2.2)"};
  std::string size = "1920x1080", path_name = "orbit";
  int frames = 17, keyint = 8, reps = 9, path_frames = 60, quality = 80, floor_reps = 31, intra_every = 8;
  std::vector<int> thread_counts = {1, 2};
  app.add_option("--size", size, "WxH");
  app.add_option("--path", path_name, "mmscene camera path: slide, orbit, dolly, pan, walk");
  app.add_option("--frames", frames, "frames rendered and encoded")->check(CLI::Range(3, 1000));
  app.add_option("--path-frames", path_frames,
                 "length of the mmscene path the frames are the first of (mmbench: 60)");
  app.add_option("--keyint", keyint, "fixed keyframe spacing")->check(CLI::Range(2, 1000));
  app.add_option("--reps", reps, "timed decodes per case and thread count (median kept)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--floor-reps", floor_reps, "runs of the floor pass (median kept)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--threads", thread_counts, "decoder thread counts, comma-separated")->delimiter(',');
  app.add_option("--quality", quality, "AV1 keyframe quality, 0..100")->check(CLI::Range(0, 100));
  app.add_option("--intra-every", intra_every, "SequenceSettings::intra_every (1: all intra)");
  CLI11_PARSE(app, argc, argv);
  int w = 0, h = 0;
  if (!mm::bench::parse_size(size, w, h)) fail("bad --size '" + size + "'");
  const auto kind = mm::scene::parse_path_kind(path_name);
  if (!kind) fail("unknown path '" + path_name + "'");
  if (frames > path_frames) path_frames = frames;
  const auto start = Clock::now();
  const std::string load_start = load_average();

  // The frames: every one (frame residuals need each in-between's truth).
  std::fprintf(stderr, "mm_corrections_bench: rendering %d frames of %s at %s\n", frames, path_name.c_str(),
               size.c_str());
  const auto poses = mm::scene::make_camera_path(*kind, path_frames);
  std::vector<mm::scene::RenderedFrame> rendered;
  std::vector<mm::Camera> cameras;
  for (int i = 0; i < frames; ++i) {
    mm::Camera cam;
    cam.k = mm::scene::default_intrinsics(w, h);
    cam.cam_to_world = poses[std::size_t(i)].cam_to_world;
    cameras.push_back(cam);
    mm::scene::RenderSettings rs;
    rs.width = w;
    rs.height = h;
    rs.supersample = 1;
    rs.threads = 2;
    rendered.push_back(mm::scene::render_museum(cam, rs));
  }
  const double render_s = ms_since(start) / 1000;
  mm::enc::FrameSource source;
  source.frame_count = std::size_t(frames);
  source.width = w;
  source.height = h;
  source.camera = [&](std::size_t i) { return cameras[i]; };
  source.load = [&](std::size_t i, mm::RgbImage& c, mm::DepthImage& d) {
    c = rendered[i].color;
    d = rendered[i].depth;
  };

  // Streams A (frame residuals) and B (none); the same keyframes.
  mm::enc::SequenceSettings settings;
  settings.keyint = keyint;
  settings.adaptive_keyframes = false;
  settings.keyframe.lossless = false;
  settings.keyframe.quality = quality;
  settings.intra_every = intra_every;
  settings.frame_residuals = true;
  mm::enc::SequenceStats stats_a, stats_b;
  std::fprintf(stderr, "mm_corrections_bench: encoding with frame residuals\n");
  auto t_enc = Clock::now();
  const std::vector<std::uint8_t> stream_a = mm::enc::encode_sequence(source, settings, stats_a);
  const double enc_a_s = ms_since(t_enc) / 1000;
  settings.frame_residuals = false;
  std::fprintf(stderr, "mm_corrections_bench: encoding without frame residuals\n");
  t_enc = Clock::now();
  const std::vector<std::uint8_t> stream_b = mm::enc::encode_sequence(source, settings, stats_b);
  const double enc_b_s = ms_since(t_enc) / 1000;
  const Scanned a = scan(stream_a, "A"), b = scan(stream_b, "B");
  const std::vector<std::size_t>& keys = stats_a.keyframe_indices;
  if (keys.size() < 2) fail("fewer than two keyframes: use more --frames");

  // The predicted keyframe: node 1, if the encoder predicted it.
  const bool node1_predicted = a.nodes[1].keyframe_codec == mm::bs::kKeyframePredicted;
  // The in-between: a face frame of A with a residual, the one nearest the
  // middle of its arc (the first arc's first, if any has one).
  std::int64_t chosen = -1;
  for (std::size_t k = 0; k + 1 < keys.size() && chosen < 0; ++k) {
    const double middle = 0.5 * double(keys[k] + keys[k + 1]);
    for (std::size_t f = keys[k] + 1; f < keys[k + 1]; ++f)
      if ((a.map.frames[f].hole_patch_count & mm::bs::kFrameResidual) &&
          (chosen < 0 || std::abs(double(f) - middle) < std::abs(double(chosen) - middle)))
        chosen = std::int64_t(f);
  }
  const bool has_residual = chosen >= 0;
  if (!has_residual) chosen = std::int64_t((keys[0] + keys[1]) / 2);
  const auto f_in = std::uint32_t(chosen);
  const mm::bs::FrameRecord& rec = a.map.frames[f_in];
  if (rec.type != mm::bs::FrameType::face) fail("frame " + std::to_string(f_in) + " is not a face frame");
  const std::uint32_t face = rec.ref_id;
  const auto key_a = std::uint32_t(keys[face]), key_b = std::uint32_t(keys[face + 1]);
  // Another in-between of that face, to cache the face for the warm rows.
  const std::uint32_t neighbour = f_in > key_a + 1 ? f_in - 1 : f_in + 1;
  mm::bs::FrameResidual resd;
  if (has_residual) {
    std::string error;
    if (!mm::bs::read_frame_residual(a.map.residuals[f_in], a.map.header, resd, error)) fail(error);
  }
  const double psnr_a = mm::analysis::psnr(decoded(stream_a, f_in), rendered[f_in].color).rgb;
  const double psnr_b = mm::analysis::psnr(decoded(stream_b, f_in), rendered[f_in].color).rgb;

  // Sizes.
  std::size_t intra_payloads = 0, predicted_payloads = 0;
  for (const mm::bs::Node& n : a.nodes)
    (n.keyframe_codec == mm::bs::kKeyframePredicted ? predicted_payloads : intra_payloads) +=
        n.payload.size();
  const std::size_t predicted_intra_equivalent =
      stats_a.bytes_intra_equivalent > intra_payloads ? stats_a.bytes_intra_equivalent - intra_payloads : 0;

  MmdecStreamInfo info_a;
  {
    MmdecContext* c = open(stream_a, 1);
    mmdec_get_info(c, &info_a);
    mmdec_close(&c);
  }

  std::fprintf(stderr, "mm_corrections_bench: floor\n");
  const mm::bench::Floor floor =
      mm::bench::measure_floor(rendered[keys[0]].color, rendered[keys[1]].color, floor_reps);

  const std::uint32_t node1_frame = std::uint32_t(keys[1]);
  std::vector<Case> cases = {
      {"intra_keyframe", "intra keyframe (node 0)", &stream_a, {}, std::uint32_t(keys[0])},
      {"predicted_keyframe",
       "predicted keyframe (node 1), ref decoded",
       &stream_a,
       {std::uint32_t(keys[0])},
       node1_frame},
      {"inbetween_residual", "in-between + residual, nodes decoded", &stream_a, {key_a, key_b}, f_in},
      {"inbetween_synthesis", "in-between, no residual, nodes decoded", &stream_b, {key_a, key_b}, f_in},
      {"inbetween_residual_face_cached",
       "in-between + residual, face cached",
       &stream_a,
       {key_a, key_b, neighbour},
       f_in},
      {"inbetween_synthesis_face_cached",
       "in-between, no residual, face cached",
       &stream_b,
       {key_a, key_b, neighbour},
       f_in},
  };
  if (!node1_predicted) cases[1].name = "node 1 keyframe (NOT predicted), ref decoded";
  if (!has_residual) cases[2].name = cases[4].name = "in-between (NO residual sent), stream A";

  struct Row {
    std::string id, name;
    std::uint32_t frame;
    int threads;
    double median_ms, min_ms;
  };
  std::vector<Row> rows;
  for (const int threads : thread_counts) {
    std::fprintf(stderr, "mm_corrections_bench: timing, %d thread(s)\n", threads);
    std::vector<std::vector<double>> ms(cases.size());
    for (const Case& c : cases) time_decode(*c.stream, threads, c.before, c.frame);  // warm-up, not kept
    for (int r = 0; r < reps; ++r)
      for (std::size_t i = 0; i < cases.size(); ++i)
        ms[i].push_back(time_decode(*cases[i].stream, threads, cases[i].before, cases[i].frame));
    for (std::size_t i = 0; i < cases.size(); ++i)
      rows.push_back({cases[i].id, cases[i].name, cases[i].frame, threads, median(ms[i]),
                      *std::min_element(ms[i].begin(), ms[i].end())});
  }
  const mm::bench::Floor floor_after =
      mm::bench::measure_floor(rendered[keys[0]].color, rendered[keys[1]].color, floor_reps);

  // The report.
  std::printf("mm_corrections_bench: %s, path %s (first %d frames of a %d-frame path), supersample 1\n",
              size.c_str(), path_name.c_str(), frames, path_frames);
  std::printf(
      "encoder: keyint %d fixed, AV1 keyframes quality %d, intra_every %d; stream version %u.%u; rendered in "
      "%.0f s, encoded in %.0f s (A) and %.0f s (B)\n",
      keyint, quality, intra_every, info_a.version_major, info_a.version_minor, render_s, enc_a_s, enc_b_s);
  std::printf("keyframes at frames");
  for (std::size_t k = 0; k < keys.size(); ++k)
    std::printf(" %zu (%s, %zu B)", keys[k], codec_name(a.nodes[k].keyframe_codec),
                a.nodes[k].payload.size());
  std::printf("\n");
  std::printf("stream A (frame residuals): %zu B; stream B (none): %zu B\n", stats_a.bytes_total,
              stats_b.bytes_total);
  std::printf(
      "predicted keyframes: %zu (SequenceStats::predicted_keyframes)%s\n", stats_a.predicted_keyframes,
      stats_a.predicted_keyframes == 0 ? "  -- none: the predicted-keyframe row times an intra keyframe"
                                       : "");
  std::printf(
      "  SequenceStats: bytes_predicted_keyframes %zu (NODE chunks), bytes_intra_equivalent %zu (every "
      "keyframe intra, payloads), bytes_keyframes %zu\n",
      stats_a.bytes_predicted_keyframes, stats_a.bytes_intra_equivalent, stats_a.bytes_keyframes);
  if (predicted_payloads > 0)
    std::printf(
        "  predicted keyframes' payloads %zu B vs %zu B intra (bytes_intra_equivalent less the intra nodes' "
        "payloads): %.1f%%\n",
        predicted_payloads, predicted_intra_equivalent,
        100.0 * double(predicted_payloads) / double(predicted_intra_equivalent));
  if (!node1_predicted) std::printf("  node 1 (frame %u) is NOT predicted in this stream\n", node1_frame);
  std::printf("frame residuals: %zu frames, %zu B (SequenceStats::residual_frames, bytes_residuals)\n",
              stats_a.residual_frames, stats_a.bytes_residuals);
  if (has_residual)
    std::printf(
        "in-between timed: frame %u (face %u, nodes at frames %u and %u, t %.3f), its RESD %ux%u at (%u,%u), "
        "%zu B payload; PSNR %.2f dB with it, %.2f dB without (stream B)\n",
        f_in, face, key_a, key_b, rec.t / 65536.0, resd.width, resd.height, resd.x, resd.y,
        resd.payload.size(), psnr_a, psnr_b);
  else
    std::printf("in-between timed: frame %u -- NO face frame of stream A has a residual (kFrameResidual)\n",
                f_in);
  std::printf(
      "floor: out[i] = (a[i] + b[i] + 1) >> 1 over keyframes %zu and %zu (RGB bytes), caches flushed "
      "(mmbench's measure_floor, %d runs): %.3f ms from memory, %.3f ms in cache; after the timings %.3f / "
      "%.3f ms\n",
      keys[0], keys[1], floor_reps, floor.cold_ms, floor.hot_ms, floor_after.cold_ms, floor_after.hot_ms);
  std::printf(
      "Medians of %d decodes, each in a fresh mmdec context (mmdec_open on memory), the frames listed "
      "decoded first, untimed; x floor over the floor from memory.\n",
      reps);
  std::printf("load average %s at the start, %s at the end\n\n", load_start.c_str(), load_average().c_str());
  std::printf("%-44s %6s %8s %10s %10s %9s\n", "case", "frame", "threads", "median_ms", "min_ms", "x floor");
  for (const Row& r : rows)
    std::printf("%-44s %6u %8d %10.3f %10.3f %8.1fx\n", r.name.c_str(), r.frame, r.threads, r.median_ms,
                r.min_ms, r.median_ms / floor.cold_ms);
  std::printf("%-44s %6s %8d %10.3f %10s %8.1fx\n", "floor (from memory)", "-", 1, floor.cold_ms, "-", 1.0);
  std::printf("\ncase,frame,threads,median_ms,min_ms,floor_ms,x_floor\n");
  for (const Row& r : rows)
    std::printf("%s,%u,%d,%.3f,%.3f,%.3f,%.2f\n", r.id.c_str(), r.frame, r.threads, r.median_ms, r.min_ms,
                floor.cold_ms, r.median_ms / floor.cold_ms);
  std::printf("floor,-,1,%.3f,-,%.3f,1.00\n", floor.cold_ms, floor.cold_ms);
  std::printf(
      "sizes,predicted_payload_bytes,intra_equivalent_bytes,bytes_predicted_keyframes,"
      "bytes_intra_equivalent,bytes_residuals,residual_frames\n");
  std::printf("sizes,%zu,%zu,%zu,%zu,%zu,%zu\n", predicted_payloads, predicted_intra_equivalent,
              stats_a.bytes_predicted_keyframes, stats_a.bytes_intra_equivalent, stats_a.bytes_residuals,
              stats_a.residual_frames);
  std::printf("\nmm_corrections_bench: %.0f s\n", ms_since(start) / 1000);
  return 0;
}
