#include "rd_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace rd {
namespace {

constexpr int kPanelW = 720, kPanelH = 520;
constexpr int kLeft = 70, kRight = 20, kTop = 40, kBottom = 60;  // plot area margins in a panel
const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kGrey(150, 150, 150);

// BGR; ours first in a colour that stands out.
cv::Scalar colour(std::size_t i) {
  static const cv::Scalar palette[] = {{40, 40, 220},  {200, 120, 30}, {60, 160, 60},
                                       {160, 60, 160}, {30, 170, 220}, {120, 120, 120}};
  return palette[i % (sizeof palette / sizeof palette[0])];
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45,
          const cv::Scalar& c = kBlack) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

// Maps data to pixels inside one panel.
struct Axes {
  cv::Rect area;
  double x0, x1;  // log10(kbit/s)
  double y0, y1;  // dB
  cv::Point2d at(double kbps, double db) const {
    const double u = (std::log10(kbps) - x0) / (x1 - x0), v = (db - y0) / (y1 - y0);
    return {area.x + u * area.width, area.y + (1 - v) * area.height};
  }
};

// Ticks at 1, 2, 5 x 10^k inside [x0, x1] (log10 units).
std::vector<double> log_ticks(double x0, double x1) {
  std::vector<double> out;
  for (int e = int(std::floor(x0)); e <= int(std::ceil(x1)); ++e)
    for (const double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, e);
      if (std::log10(v) >= x0 - 1e-9 && std::log10(v) <= x1 + 1e-9) out.push_back(v);
    }
  return out;
}

cv::Point pixel(const cv::Point2d& p) {
  return {int(std::lround(p.x)), int(std::lround(p.y))};
}

void draw_panel(cv::Mat& panel, const PathResult& r, const std::vector<std::string>& codecs) {
  double kmin = INFINITY, kmax = -INFINITY, dmin = INFINITY, dmax = -INFINITY;
  for (const RdPoint& p : r.points) {
    if (!(p.kbps > 0) || !std::isfinite(p.psnr)) continue;
    kmin = std::min(kmin, p.kbps), kmax = std::max(kmax, p.kbps);
    dmin = std::min(dmin, p.psnr), dmax = std::max(dmax, p.psnr);
  }
  if (std::isfinite(r.format_ceiling_psnr)) dmax = std::max(dmax, r.format_ceiling_psnr);
  if (!std::isfinite(kmin)) {
    text(panel, r.path + ": no points", {kLeft, kTop + 20});
    return;
  }
  Axes ax{cv::Rect(kLeft, kTop, kPanelW - kLeft - kRight, kPanelH - kTop - kBottom), std::log10(kmin) - 0.05,
          std::log10(kmax) + 0.05, std::floor(dmin - 0.5), std::ceil(dmax + 0.5)};

  for (const double v : log_ticks(ax.x0, ax.x1)) {
    const int x = pixel(ax.at(v, ax.y0)).x;
    cv::line(panel, {x, ax.area.y}, {x, ax.area.br().y}, kGrid);
    cv::line(panel, {x, ax.area.br().y}, {x, ax.area.br().y + 5}, kBlack);
    char label[32];
    std::snprintf(label, sizeof label, "%g", v);
    text(panel, label, {x - 12, ax.area.br().y + 20}, 0.4);
  }
  const double step = ax.y1 - ax.y0 > 12 ? 2 : 1;
  for (double d = std::ceil(ax.y0 / step) * step; d <= ax.y1 + 1e-9; d += step) {
    const int y = pixel(ax.at(std::pow(10.0, ax.x0), d)).y;
    cv::line(panel, {ax.area.x, y}, {ax.area.br().x, y}, kGrid);
    cv::line(panel, {ax.area.x - 5, y}, {ax.area.x, y}, kBlack);
    text(panel, std::to_string(int(d)), {ax.area.x - 30, y + 5}, 0.4);
  }
  cv::rectangle(panel, ax.area, kBlack);
  text(panel, "kbit/s (log)", {ax.area.x + ax.area.width / 2 - 40, kPanelH - 15});
  text(panel, "dB", {10, ax.area.y + ax.area.height / 2});
  char title[160];
  std::snprintf(title, sizeof title, "%s  %dx%d ss%d, %d frames, peers %s, RGB PSNR", r.path.c_str(), r.width,
                r.height, r.supersample, r.frames, r.pix_fmt.c_str());
  text(panel, title, {kLeft, 25}, 0.55);

  if (std::isfinite(r.format_ceiling_psnr)) {  // dashed: where the peers' pixel format alone ends
    const int y = pixel(ax.at(kmin, r.format_ceiling_psnr)).y;
    for (int x = ax.area.x; x < ax.area.br().x; x += 12) cv::line(panel, {x, y}, {x + 6, y}, kGrey);
    text(panel, r.pix_fmt + " round trip", {ax.area.x + 5, y - 5}, 0.4, kGrey);
  }

  for (std::size_t c = 0; c < codecs.size(); ++c) {
    std::vector<cv::Point> pts;
    for (const RdPoint& p : r.points)
      if (p.codec == codecs[c] && p.kbps > 0 && std::isfinite(p.psnr))
        pts.push_back(pixel(ax.at(p.kbps, p.psnr)));
    std::sort(pts.begin(), pts.end(), [](const cv::Point& a, const cv::Point& b) { return a.x < b.x; });
    for (std::size_t i = 1; i < pts.size(); ++i)
      cv::line(panel, pts[i - 1], pts[i], colour(c), 2, cv::LINE_AA);
    for (const cv::Point& p : pts) cv::circle(panel, p, 4, colour(c), cv::FILLED, cv::LINE_AA);
    // Legend, bottom right of the plot area (RD curves rise to the upper left).
    const cv::Point at(ax.area.br().x - 110, ax.area.br().y - 20 * int(codecs.size() - c));
    cv::line(panel, at, at + cv::Point(25, 0), colour(c), 2, cv::LINE_AA);
    cv::circle(panel, at + cv::Point(12, 0), 4, colour(c), cv::FILLED, cv::LINE_AA);
    text(panel, codecs[c], at + cv::Point(32, 5));
  }
}

}  // namespace

void write_plot(const std::filesystem::path& file, const std::vector<PathResult>& results,
                const std::vector<std::string>& codecs) {
  if (results.empty()) return;
  const int cols = results.size() > 1 ? 2 : 1;
  const int rows = int((results.size() + std::size_t(cols) - 1) / std::size_t(cols));
  cv::Mat image(rows * kPanelH, cols * kPanelW, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < results.size(); ++i) {
    cv::Mat panel = image(cv::Rect(int(i % std::size_t(cols)) * kPanelW, int(i / std::size_t(cols)) * kPanelH,
                                   kPanelW, kPanelH));
    draw_panel(panel, results[i], codecs);
  }
  if (!cv::imwrite(file.string(), image)) throw std::runtime_error(file.string() + ": cannot write the plot");
}

}  // namespace rd
