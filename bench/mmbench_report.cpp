// What mmbench prints and writes: the table of measurements, the paths
// combined, the Pareto front of time against PSNR per size, the decoder goals
// (speed against the floor, quality against the peers) with their figures, the decoder stages, and the CSV.
#include <cmath>
#include <cstdio>
#include <utility>

#include "mmbench.h"

namespace mm::bench {
namespace {

// The codec as mmenc writes it by default: 1 px quadtree, bilinear drawing.
constexpr double kDefaultThreshold = 1.0;

bool same_number(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

// A configuration: everything but the path.
bool same_config(const Measurement& a, const Measurement& b) {
  return a.method == b.method && a.width == b.width && a.height == b.height &&
         same_number(a.threshold, b.threshold) && a.mode == b.mode && a.threads == b.threads;
}

std::string label(const Measurement& r) {
  if (r.method != "mm") return r.method;
  return "mm " + general(r.threshold) + "px " + r.mode + " t" + std::to_string(r.threads);
}

void print_row(const Measurement& r) {
  std::string note;
  if (!std::isnan(r.net_ms)) note = "net " + fixed(r.net_ms, 2) + " ms (less ffmpeg pipeline)";
  if (r.threads_differ) note += " OUTPUT DEPENDS ON THREADS";
  std::printf(
      "%-16s %-6s %-9s %4s %3s %-8s %2s %9s %8s %9s %9s %8s %8s  %s\n", r.method.c_str(), r.path.c_str(),
      r.size().c_str(), general(r.threshold).c_str(),
      r.method == "mm" && r.path != "all" ? std::to_string(r.motion_model).c_str() : "", r.mode.c_str(),
      r.threads ? std::to_string(r.threads).c_str() : "-", fixed(r.blocks_per_pixel, 5).c_str(),
      fixed(r.encode_ms, 0).c_str(), fixed(r.decode_ms, 3).c_str(), fixed(r.cpu_ms, 3).c_str(),
      (fixed(r.decode_ms / r.floor_ms, 1) + "x").c_str(), fixed(r.psnr_db(), 2).c_str(), note.c_str());
}

void print_header() {
  std::printf("%-16s %-6s %-9s %4s %3s %-8s %2s %9s %8s %9s %9s %8s %8s\n", "method", "path", "size", "thr",
              "mod", "mode", "th", "blocks/px", "enc_ms", "dec_ms", "cpu_ms", "x floor", "psnr_dB");
}

const Measurement* find(const std::vector<Measurement>& rows, const std::string& method, int w, int h,
                        const std::string& mode = "", int threads = -1) {
  for (const Measurement& r : rows)
    if (r.method == method && r.width == w && r.height == h &&
        (method != "mm" || r.threshold == kDefaultThreshold) && (mode.empty() || r.mode == mode) &&
        (threads < 0 || r.threads == threads))
      return &r;
  return nullptr;
}

std::vector<std::pair<int, int>> sizes_of(const std::vector<Measurement>& rows) {
  std::vector<std::pair<int, int>> sizes;
  for (const Measurement& r : rows)
    if (std::find(sizes.begin(), sizes.end(), std::pair{r.width, r.height}) == sizes.end())
      sizes.emplace_back(r.width, r.height);
  return sizes;
}

const char* verdict(bool met) {
  return met ? "met" : "NOT MET";
}

// Per size: the combined rows no other is both faster and better than.
std::vector<Measurement> pareto_front(const std::vector<Measurement>& combined, int width, int height) {
  std::vector<Measurement> points;
  for (const Measurement& r : combined)
    if (r.width == width && r.height == height && !std::isnan(r.decode_ms)) points.push_back(r);
  std::sort(points.begin(), points.end(), [](const Measurement& a, const Measurement& b) {
    return a.decode_ms != b.decode_ms ? a.decode_ms < b.decode_ms : a.psnr_db() > b.psnr_db();
  });
  std::vector<Measurement> front;
  for (const Measurement& p : points)
    if (front.empty() || p.psnr_db() > front.back().psnr_db()) front.push_back(p);
  return front;
}

// 1920x1080 in-betweens within 10x the floor on one thread.
void goal_floor(const std::vector<Measurement>& combined) {
  const Measurement* m = find(combined, "mm", 1920, 1080, "bilinear", 1);
  if (!m) {
    std::printf("  1920x1080 at <= 10x the floor, 1 thread: not measured (1920x1080 not in --sizes)\n");
    return;
  }
  const Measurement* n = find(combined, "mm", 1920, 1080, "nearest", 1);
  std::printf(
      "  1920x1080 at <= 10x the floor, 1 thread: %.2f ms = %.1fx the floor (%.3f ms; %.1fx the "
      "in-cache floor, %.3f ms; CPU time %.2f ms = %.1fx)%s -> %s\n",
      m->decode_ms, m->decode_ms / m->floor_ms, m->floor_ms, m->decode_ms / m->floor_hot_ms, m->floor_hot_ms,
      m->cpu_ms, m->cpu_ms / m->floor_ms,
      n ? ("; nearest " + fixed(n->decode_ms / n->floor_ms, 1) + "x").c_str() : "",
      verdict(m->decode_ms <= 10 * m->floor_ms));
}

void goal_threads(const std::vector<Measurement>& combined, int w, int h) {
  for (const char* mode : {"bilinear", "nearest"}) {
    const Measurement* one = find(combined, "mm", w, h, mode, 1);
    const Measurement* two = find(combined, "mm", w, h, mode, 2);
    if (!one || !two) continue;
    const double s = one->decode_ms / two->decode_ms;
    std::printf("    %dx%d %-8s %.3f -> %.3f ms: %.2fx (CPU time %.3f -> %.3f ms) -> %s\n", w, h, mode,
                one->decode_ms, two->decode_ms, s, one->cpu_ms, two->cpu_ms, verdict(s >= 1.7));
  }
}

void goal_zbuffer(const std::vector<Measurement>& combined, int w, int h) {
  const Measurement* m = find(combined, "mm", w, h, "nearest", 1);
  const Measurement* z = find(combined, "zbuffer", w, h);
  if (!m || !z) return;
  const double s = z->decode_ms / m->decode_ms, loss = z->psnr_db() - m->psnr_db();
  const Measurement* bl = find(combined, "mm", w, h, "bilinear", 1);
  std::printf(
      "    %dx%d %.2f vs %.2f ms: %.1fx (CPU %.1fx), %.2f vs %.2f dB: loss %.2f dB (bilinear: %.1fx, loss "
      "%.2f dB) -> %s\n",
      w, h, m->decode_ms, z->decode_ms, s, z->cpu_ms / m->cpu_ms, m->psnr_db(), z->psnr_db(), loss,
      bl ? z->decode_ms / bl->decode_ms : kNa, bl ? z->psnr_db() - bl->psnr_db() : kNa,
      verdict(s >= 6 && loss <= 0.3));
}

void goal_peers(const std::vector<Measurement>& combined, int w, int h, const char* peer) {
  const Measurement* m = find(combined, "mm", w, h, "bilinear", 1);
  const Measurement* p = find(combined, peer, w, h);
  if (!m || !p) return;
  const double s = p->decode_ms / m->decode_ms, net = p->net_ms / m->decode_ms;
  const double gain = m->psnr_db() - p->psnr_db(), cpu = p->cpu_ms / m->cpu_ms;
  if (std::string(peer) == "minterpolate")
    std::printf(
        "    %dx%d %.2f ms vs %.1f ms wall (%.1f net): %.0fx wall, %.0fx net (CPU %.0fx); %+.2f dB -> %s\n",
        w, h, m->decode_ms, p->decode_ms, p->net_ms, s, net, cpu, gain, verdict(net >= 20 && gain >= 6));
  else
    std::printf("    %dx%d %.2f vs %.2f ms: %.1fx (CPU %.1fx); %+.2f dB -> %s\n", w, h, m->decode_ms,
                p->decode_ms, s, cpu, gain, verdict(s >= 10 && gain > 0));
}

void print_stage(const StageTimes& s) {
  const double total = s.reset_ms + s.draw_ms + s.merge_ms + s.fill_ms;
  std::printf(
      "  %-6s %-9s %-8s %4g %8zu %6.2f%% %8.3f %8.3f (%2.0f%%) %8.3f (%2.0f%%) %8.3f (%2.0f%%) %8.3f\n",
      s.path.c_str(), (std::to_string(s.width) + "x" + std::to_string(s.height)).c_str(), s.mode.c_str(),
      s.threshold, std::size_t(s.blocks), 100 * s.hole_share, s.reset_ms, s.draw_ms, 100 * s.draw_ms / total,
      s.merge_ms, 100 * s.merge_ms / total, s.fill_ms, 100 * s.fill_ms / total, total);
}

// Per size, mode and threshold, the paths' means.
std::vector<StageTimes> combine_stages(const std::vector<StageTimes>& stages) {
  std::vector<StageTimes> out;
  std::vector<int> counts;
  for (const StageTimes& s : stages) {
    std::size_t k = 0;
    while (k < out.size() && !(out[k].width == s.width && out[k].height == s.height &&
                               out[k].mode == s.mode && out[k].threshold == s.threshold))
      ++k;
    if (k == out.size()) {
      out.push_back({"all", s.mode, s.width, s.height, s.threshold});
      counts.push_back(0);
    }
    StageTimes& c = out[k];
    c.blocks += s.blocks;
    c.hole_share += s.hole_share;
    c.reset_ms += s.reset_ms;
    c.draw_ms += s.draw_ms;
    c.merge_ms += s.merge_ms;
    c.fill_ms += s.fill_ms;
    ++counts[k];
  }
  for (std::size_t k = 0; k < out.size(); ++k)
    for (double* v : {&out[k].hole_share, &out[k].reset_ms, &out[k].draw_ms, &out[k].merge_ms,
                      &out[k].fill_ms, &out[k].blocks})
      *v /= counts[k];
  return out;
}

}  // namespace

std::vector<Measurement> combine_paths(const std::vector<Measurement>& rows) {
  std::vector<Measurement> out;
  std::vector<int> counts;
  for (const Measurement& r : rows) {
    std::size_t k = 0;
    while (k < out.size() && !same_config(out[k], r)) ++k;
    if (k == out.size()) {
      Measurement m = r;
      m.path = "all";
      m.decode_ms = m.net_ms = m.encode_ms = m.cpu_ms = 0;
      m.blocks_per_pixel = std::isnan(r.blocks_per_pixel) ? kNa : 0;
      m.error = {};
      m.motion_model = -1;
      m.threads_differ = false;
      out.push_back(m);
      counts.push_back(0);
    }
    Measurement& m = out[k];
    m.decode_ms += r.decode_ms;
    m.cpu_ms += r.cpu_ms;
    m.net_ms += r.net_ms;
    m.encode_ms += r.encode_ms;
    m.blocks_per_pixel += r.blocks_per_pixel;
    m.error.add(r.error.total());
    m.threads_differ = m.threads_differ || r.threads_differ;
    ++counts[k];
  }
  for (std::size_t k = 0; k < out.size(); ++k)
    for (double* v :
         {&out[k].decode_ms, &out[k].cpu_ms, &out[k].net_ms, &out[k].encode_ms, &out[k].blocks_per_pixel})
      *v /= counts[k];
  return out;
}

void print_table(const std::vector<Measurement>& rows, const std::vector<Measurement>& combined) {
  std::printf(
      "\nPer arc (mod: motion model the encoder chose, 0 polynomial / 1 projective; th: threads; enc_ms: "
      "encode_arc, once;\ndec_ms: median wall time per in-between; cpu_ms: its CPU time, all threads "
      "(ffmpeg: the child's); x floor: dec_ms over the\nfloor pass (from memory) at that size; psnr: summed "
      "error of the in-betweens against their renders)\n");
  print_header();
  for (const Measurement& r : rows) print_row(r);
  std::printf("\nPaths combined (dec_ms: mean over paths; psnr: summed error over all paths' in-betweens)\n");
  print_header();
  for (const Measurement& r : combined) print_row(r);
}

void print_pareto(const std::vector<Measurement>& combined) {
  std::printf(
      "\nPareto front, time per frame against PSNR, paths combined (faster first; each better than "
      "all faster ones)\n");
  for (const auto& [w, h] : sizes_of(combined)) {
    std::printf("  %dx%d:\n", w, h);
    for (const Measurement& p : pareto_front(combined, w, h))
      std::printf("    %-32s %9.3f ms %7.1fx floor %7.2f dB\n", label(p).c_str(), p.decode_ms,
                  p.decode_ms / p.floor_ms, p.psnr_db());
  }
}

void print_goals(const std::vector<Measurement>& combined) {
  std::printf("\nGoals (paths combined; the codec at %g px, bilinear, unless said otherwise)\n",
              kDefaultThreshold);
  goal_floor(combined);
  const auto sizes = sizes_of(combined);
  std::printf(
      "  >= 1.7x from 1 to 2 threads (wall time; it needs a second core free of other work: see the "
      "load average):\n");
  for (const auto& [w, h] : sizes) goal_threads(combined, w, h);
  std::printf(
      "  >= 6x faster than the per-pixel Z-buffer at 1 px with <= 0.3 dB loss (both nearest pixel):\n");
  for (const auto& [w, h] : sizes) goal_zbuffer(combined, w, h);
  std::printf(
      "  >= 20x faster than minterpolate with >= 6 dB more (verdict on its net time, the stricter):\n");
  for (const auto& [w, h] : sizes) goal_peers(combined, w, h, "minterpolate");
  std::printf("  >= 10x faster than warpFrame + inpaint with higher PSNR:\n");
  for (const auto& [w, h] : sizes) goal_peers(combined, w, h, "opencv-warpframe");
}

void print_stages(const std::vector<StageTimes>& stages) {
  if (stages.empty()) return;
  std::printf(
      "\nDecoder stages, one thread, CPU time per in-between (ms; share of the total), paths combined "
      "(mean), then per path\n");
  std::printf("  %-6s %-9s %-8s %4s %8s %7s %8s %14s %14s %14s %8s\n", "path", "size", "mode", "thr",
              "blocks", "holes", "clear", "draw", "merge", "fill", "total");
  for (const StageTimes& s : combine_stages(stages)) print_stage(s);
  for (const StageTimes& s : stages) print_stage(s);
}

void write_measurements(const std::string& file, const std::vector<Measurement>& rows) {
  std::vector<std::vector<std::string>> csv = {{"method", "path", "size", "threshold", "mode", "threads",
                                                "blocks_per_pixel", "decode_ms", "floor_ms", "psnr_db"}};
  for (const Measurement& r : rows)
    csv.push_back({r.method, r.path, r.size(), general(r.threshold, ""), r.mode,
                   r.threads ? std::to_string(r.threads) : "", general(r.blocks_per_pixel, ""),
                   general(r.decode_ms, ""), general(r.floor_ms, ""), fixed(r.psnr_db(), 4, "")});
  write_csv(file, csv);
}

}  // namespace mm::bench
