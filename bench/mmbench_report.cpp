#include "mmbench_report.h"

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>

namespace mm::bench {
namespace {

// "-" for a figure that does not apply.
std::string fixed(double v, int decimals) {
  if (std::isnan(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string general(double v) {
  if (std::isnan(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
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
                        double threshold = kNa, const std::string& mode = "", int threads = -1) {
  for (const Measurement& r : rows)
    if (r.method == method && r.width == w && r.height == h &&
        (std::isnan(threshold) || r.threshold == threshold) && (mode.empty() || r.mode == mode) &&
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

// The codec as mmenc writes it by default: 1 px quadtree, bilinear drawing.
constexpr double kDefaultThreshold = 1.0;

}  // namespace

void print_table(const std::vector<Measurement>& rows, const std::vector<Measurement>& combined) {
  std::printf(
      "\nPer arc (mod: motion model the encoder chose, 0 polynomial / 1 projective; th: threads; enc_ms: "
      "encode_arc, once;\ndec_ms: median wall time per in-between; cpu_ms: its CPU time, all threads "
      "(ffmpeg: "
      "the child's); x floor: dec_ms over the\nfloor pass (from memory) at that size; psnr: summed error of "
      "the "
      "in-betweens against their renders)\n");
  print_header();
  for (const Measurement& r : rows) print_row(r);
  std::printf("\nPaths combined (dec_ms: mean over paths; psnr: summed error over all paths' in-betweens)\n");
  print_header();
  for (const Measurement& r : combined) print_row(r);
}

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
  const auto sizes = sizes_of(combined);

  // 1. 1920x1080 in-betweens within 10x the floor on one thread.
  if (const Measurement* m = find(combined, "mm", 1920, 1080, kDefaultThreshold, "bilinear", 1)) {
    const Measurement* n = find(combined, "mm", 1920, 1080, kDefaultThreshold, "nearest", 1);
    std::printf(
        "  1920x1080 at <= 10x the floor, 1 thread: %.2f ms = %.1fx the floor (%.3f ms; %.1fx the "
        "in-cache floor, %.3f ms; CPU time %.2f ms = %.1fx)%s -> %s\n",
        m->decode_ms, m->decode_ms / m->floor_ms, m->floor_ms, m->decode_ms / m->floor_hot_ms,
        m->floor_hot_ms, m->cpu_ms, m->cpu_ms / m->floor_ms,
        n ? ("; nearest " + fixed(n->decode_ms / n->floor_ms, 1) + "x").c_str() : "",
        verdict(m->decode_ms <= 10 * m->floor_ms));
  } else {
    std::printf("  1920x1080 at <= 10x the floor, 1 thread: not measured (1920x1080 not in --sizes)\n");
  }

  // 2..5, per size.
  std::printf(
      "  >= 1.7x from 1 to 2 threads (wall time; it needs a second core free of other work: see the "
      "load average):\n");
  for (const auto& [w, h] : sizes)
    for (const char* mode : {"bilinear", "nearest"}) {
      const Measurement* one = find(combined, "mm", w, h, kDefaultThreshold, mode, 1);
      const Measurement* two = find(combined, "mm", w, h, kDefaultThreshold, mode, 2);
      if (!one || !two) continue;
      const double s = one->decode_ms / two->decode_ms;
      std::printf("    %dx%d %-8s %.3f -> %.3f ms: %.2fx (CPU time %.3f -> %.3f ms) -> %s\n", w, h, mode,
                  one->decode_ms, two->decode_ms, s, one->cpu_ms, two->cpu_ms, verdict(s >= 1.7));
    }
  std::printf(
      "  >= 6x faster than the per-pixel Z-buffer at 1 px with <= 0.3 dB loss (both nearest pixel):\n");
  for (const auto& [w, h] : sizes) {
    const Measurement* m = find(combined, "mm", w, h, kDefaultThreshold, "nearest", 1);
    const Measurement* z = find(combined, "zbuffer", w, h);
    if (!m || !z) continue;
    const double s = z->decode_ms / m->decode_ms, loss = z->psnr_db() - m->psnr_db();
    const Measurement* bl = find(combined, "mm", w, h, kDefaultThreshold, "bilinear", 1);
    std::printf(
        "    %dx%d %.2f vs %.2f ms: %.1fx (CPU %.1fx), %.2f vs %.2f dB: loss %.2f dB (bilinear: %.1fx, loss "
        "%.2f dB) -> %s\n",
        w, h, m->decode_ms, z->decode_ms, s, z->cpu_ms / m->cpu_ms, m->psnr_db(), z->psnr_db(), loss,
        bl ? z->decode_ms / bl->decode_ms : kNa, bl ? z->psnr_db() - bl->psnr_db() : kNa,
        verdict(s >= 6 && loss <= 0.3));
  }
  std::printf(
      "  >= 20x faster than minterpolate with >= 6 dB more (verdict on its net time, the stricter):\n");
  for (const auto& [w, h] : sizes) {
    const Measurement* m = find(combined, "mm", w, h, kDefaultThreshold, "bilinear", 1);
    const Measurement* p = find(combined, "minterpolate", w, h);
    if (!m || !p) continue;
    const double wall = p->decode_ms / m->decode_ms, net = p->net_ms / m->decode_ms;
    const double gain = m->psnr_db() - p->psnr_db();
    std::printf(
        "    %dx%d %.2f ms vs %.1f ms wall (%.1f net): %.0fx wall, %.0fx net (CPU %.0fx); %+.2f dB -> %s\n",
        w, h, m->decode_ms, p->decode_ms, p->net_ms, wall, net, p->cpu_ms / m->cpu_ms, gain,
        verdict(net >= 20 && gain >= 6));
  }
  std::printf("  >= 10x faster than warpFrame + inpaint with higher PSNR:\n");
  for (const auto& [w, h] : sizes) {
    const Measurement* m = find(combined, "mm", w, h, kDefaultThreshold, "bilinear", 1);
    const Measurement* p = find(combined, "opencv-warpframe", w, h);
    if (!m || !p) continue;
    const double s = p->decode_ms / m->decode_ms, gain = m->psnr_db() - p->psnr_db();
    std::printf("    %dx%d %.2f vs %.2f ms: %.1fx (CPU %.1fx); %+.2f dB -> %s\n", w, h, m->decode_ms,
                p->decode_ms, s, p->cpu_ms / m->cpu_ms, gain, verdict(s >= 10 && gain > 0));
  }
}

}  // namespace mm::bench
