#include "mmbench_plot.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <utility>

#include "mmbench_report.h"

namespace mm::bench {
namespace {

constexpr int kPanelW = 560, kPanelH = 420, kLeft = 60, kRight = 20, kTop = 40, kBottom = 50;
constexpr int kLegendEntryW = 230, kLegendRowH = 22;
const cv::Scalar kBlack(0, 0, 0), kGrey(170, 170, 170), kLight(230, 230, 230);

enum class Marker { disc, ring, square, triangle, diamond };

struct Style {
  const char* name;
  cv::Scalar colour;  // BGR
  Marker marker;
};

// Every kind of point on the chart, in legend order.
const Style kStyles[] = {
    {"mm nearest, 1 thread", {200, 90, 20}, Marker::disc},
    {"mm bilinear, 1 thread", {40, 160, 40}, Marker::disc},
    {"mm nearest, 2 threads", {200, 90, 20}, Marker::ring},
    {"mm bilinear, 2 threads", {40, 160, 40}, Marker::ring},
    {"zbuffer (per-pixel)", {30, 30, 220}, Marker::square},
    {"opencv-warpframe", {180, 40, 180}, Marker::triangle},
    {"minterpolate", {0, 140, 255}, Marker::diamond},
};

int style_of(const Measurement& r) {
  if (r.method == "zbuffer") return 4;
  if (r.method == "opencv-warpframe") return 5;
  if (r.method == "minterpolate") return 6;
  return (r.mode == "bilinear" ? 1 : 0) + (r.threads == 2 ? 2 : 0);
}

void draw_marker(cv::Mat& img, cv::Point p, const Style& s) {
  const int r = 5;
  switch (s.marker) {
    case Marker::disc: cv::circle(img, p, r, s.colour, cv::FILLED, cv::LINE_AA); break;
    case Marker::ring: cv::circle(img, p, r + 1, s.colour, 2, cv::LINE_AA); break;
    case Marker::square:
      cv::rectangle(img, p - cv::Point(r, r), p + cv::Point(r, r), s.colour, cv::FILLED);
      break;
    case Marker::triangle: {
      const std::vector<cv::Point> t = {p + cv::Point(0, -r - 1), p + cv::Point(r + 1, r),
                                        p + cv::Point(-r - 1, r)};
      cv::fillConvexPoly(img, t, s.colour, cv::LINE_AA);
      break;
    }
    case Marker::diamond: {
      const std::vector<cv::Point> d = {p + cv::Point(0, -r - 1), p + cv::Point(r + 1, 0),
                                        p + cv::Point(0, r + 1), p + cv::Point(-r - 1, 0)};
      cv::fillConvexPoly(img, d, s.colour, cv::LINE_AA);
      break;
    }
  }
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.4,
          const cv::Scalar& c = kBlack) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 1 ? "%.2g" : "%.0f", v);
  return buf;
}

void draw_panel(cv::Mat& img, cv::Point origin, int w, int h, const std::vector<Measurement>& combined) {
  std::vector<const Measurement*> pts;
  double floor = kNa;
  for (const Measurement& r : combined)
    if (r.width == w && r.height == h && std::isfinite(r.psnr_db()) && r.decode_ms > 0) {
      pts.push_back(&r);
      floor = r.floor_ms;
    }
  const cv::Rect plot(origin.x + kLeft, origin.y + kTop, kPanelW - kLeft - kRight, kPanelH - kTop - kBottom);
  text(img, std::to_string(w) + "x" + std::to_string(h), {origin.x + kPanelW / 2 - 40, origin.y + 25}, 0.6);
  cv::rectangle(img, plot, kBlack, 1);
  if (pts.empty()) return;

  double t0 = floor > 0 ? floor : pts[0]->decode_ms, t1 = t0, q0 = pts[0]->psnr_db(), q1 = q0;
  for (const Measurement* p : pts) {
    t0 = std::min(t0, p->decode_ms);
    t1 = std::max(t1, p->decode_ms);
    q0 = std::min(q0, p->psnr_db());
    q1 = std::max(q1, p->psnr_db());
  }
  const double lx0 = std::floor(std::log10(t0 * 0.8)), lx1 = std::ceil(std::log10(t1 * 1.25));
  const double y0 = std::floor(q0 - 1), y1 = std::ceil(q1 + 1);
  auto px = [&](double ms, double db) {
    return cv::Point(plot.x + int(std::lround((std::log10(ms) - lx0) / (lx1 - lx0) * plot.width)),
                     plot.y + plot.height - int(std::lround((db - y0) / (y1 - y0) * plot.height)));
  };
  // Grid and ticks: 1, 2, 5 per decade (labelled only at the decades when
  // there are many); PSNR every 1, 2 or 5 dB.
  const bool crowded = lx1 - lx0 > 3;
  for (double d = lx0; d < lx1 + 0.5; ++d)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, d);
      if (std::log10(v) > lx1 + 1e-9) continue;
      const int x = px(v, y0).x;
      cv::line(img, {x, plot.y}, {x, plot.y + plot.height}, m == 1 ? kGrey : kLight, 1);
      if (m == 1 || !crowded) text(img, tick_label(v), {x - 8, plot.y + plot.height + 16}, 0.35);
    }
  const double step = y1 - y0 > 20 ? 5 : y1 - y0 > 8 ? 2 : 1;
  for (double v = std::ceil(y0 / step) * step; v <= y1; v += step) {
    const int y = px(1, v).y;
    cv::line(img, {plot.x, y}, {plot.x + plot.width, y}, kLight, 1);
    text(img, tick_label(v), {plot.x - 28, y + 4}, 0.35);
  }
  text(img, "ms per in-between frame (log)", {plot.x + plot.width / 2 - 90, plot.y + plot.height + 36});
  text(img, "PSNR dB", {origin.x + 4, plot.y - 8});
  if (floor > 0) {
    const int x = px(floor, y0).x;
    for (int y = plot.y; y < plot.y + plot.height; y += 8) cv::line(img, {x, y}, {x, y + 4}, kBlack, 1);
    text(img, "floor", {x + 3, plot.y + 12}, 0.35);
  }
  const std::vector<Measurement> front = pareto_front(combined, w, h);
  for (std::size_t i = 1; i < front.size(); ++i)
    cv::line(img, px(front[i - 1].decode_ms, front[i - 1].psnr_db()),
             px(front[i].decode_ms, front[i].psnr_db()), kBlack, 1, cv::LINE_AA);
  for (const Measurement* p : pts) {
    const cv::Point at = px(p->decode_ms, p->psnr_db());
    draw_marker(img, at, kStyles[style_of(*p)]);
    if (p->method == "mm" && p->threads == 1)
      text(img, tick_label(p->threshold), at + cv::Point(6, p->mode == "nearest" ? 12 : -6), 0.33,
           kStyles[style_of(*p)].colour);
  }
}

}  // namespace

void write_plot(const std::string& file, const std::vector<Measurement>& combined) {
  std::vector<std::pair<int, int>> sizes;
  for (const Measurement& r : combined)
    if (std::find(sizes.begin(), sizes.end(), std::pair{r.width, r.height}) == sizes.end())
      sizes.emplace_back(r.width, r.height);
  const int panels = std::max<int>(1, int(sizes.size()));
  const int width = kPanelW * panels, per_row = std::max(1, (width - 20) / kLegendEntryW);
  const int entries = int(std::size(kStyles)) + 1, legend_rows = (entries + per_row - 1) / per_row;
  cv::Mat img(kPanelH + legend_rows * kLegendRowH + 20, width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < sizes.size(); ++i)
    draw_panel(img, {int(i) * kPanelW, 0}, sizes[i].first, sizes[i].second, combined);
  // Legend along the bottom, as many entries to a row as fit.
  int x = 20, y = kPanelH + 16;
  for (const Style& s : kStyles) {
    draw_marker(img, {x, y - 4}, s);
    text(img, s.name, {x + 12, y});
    x += kLegendEntryW;
    if (x + kLegendEntryW > img.cols) {
      x = 20;
      y += kLegendRowH;
    }
  }
  cv::line(img, {x, y - 4}, {x + 20, y - 4}, kBlack, 1, cv::LINE_AA);
  text(img, "Pareto front; labels: quadtree threshold, px", {x + 26, y});
  if (!cv::imwrite(file, img)) throw std::runtime_error("mmbench: cannot write " + file);
}

}  // namespace mm::bench
