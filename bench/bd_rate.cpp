#include "bd_rate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <utility>

namespace mm::bench {
namespace {

// log(rate) = c0 + c1 u + c2 u^2 + c3 u^3 with u = (psnr - centre) / scale:
// centring and scaling PSNR keeps the normal equations well conditioned
// (raw PSNR around 30 dB would put 30^6 into them).
struct Cubic {
  std::array<double, 4> c{};
  double centre = 0, scale = 1;

  // Integral of the polynomial over psnr in [a, b].
  double integral(double a, double b) const {
    auto antiderivative = [&](double u) {
      return u * (c[0] + u * (c[1] / 2 + u * (c[2] / 3 + u * c[3] / 4)));
    };
    return scale * (antiderivative((b - centre) / scale) - antiderivative((a - centre) / scale));
  }
};

// Least-squares cubic through the points, by the normal equations solved with
// partial pivoting; nullopt if they are singular (fewer than 4 distinct PSNRs).
std::optional<Cubic> fit_log_rate(const std::vector<RatePoint>& points) {
  Cubic fit;
  double lo = points.front().psnr, hi = lo, sum = 0;
  for (const RatePoint& p : points) {
    lo = std::min(lo, p.psnr);
    hi = std::max(hi, p.psnr);
    sum += p.psnr;
  }
  fit.centre = sum / double(points.size());
  fit.scale = std::max((hi - lo) / 2, 1e-9);

  std::array<std::array<double, 5>, 4> m{};  // [A | b] with A = V^T V, b = V^T y
  for (const RatePoint& p : points) {
    const double u = (p.psnr - fit.centre) / fit.scale;
    const std::array<double, 4> v = {1, u, u * u, u * u * u};
    for (std::size_t i = 0; i < 4; ++i) {
      for (std::size_t j = 0; j < 4; ++j) m[i][j] += v[i] * v[j];
      m[i][4] += v[i] * std::log(p.rate);
    }
  }
  for (std::size_t col = 0; col < 4; ++col) {
    std::size_t pivot = col;
    for (std::size_t r = col + 1; r < 4; ++r)
      if (std::abs(m[r][col]) > std::abs(m[pivot][col])) pivot = r;
    if (std::abs(m[pivot][col]) < 1e-12) return std::nullopt;
    std::swap(m[col], m[pivot]);
    for (std::size_t r = 0; r < 4; ++r) {
      if (r == col) continue;
      const double f = m[r][col] / m[col][col];
      for (std::size_t k = col; k < 5; ++k) m[r][k] -= f * m[col][k];
    }
  }
  for (std::size_t i = 0; i < 4; ++i) fit.c[i] = m[i][4] / m[i][i];
  return fit;
}

std::vector<RatePoint> usable(const std::vector<RatePoint>& points) {
  std::vector<RatePoint> out;
  for (const RatePoint& p : points)
    if (std::isfinite(p.rate) && p.rate > 0 && std::isfinite(p.psnr)) out.push_back(p);
  return out;
}

bool enough(const std::vector<RatePoint>& points) {
  std::set<double> distinct;
  for (const RatePoint& p : points) distinct.insert(p.psnr);
  return distinct.size() >= 4;
}

std::pair<double, double> psnr_range(const std::vector<RatePoint>& points) {
  const auto [lo, hi] = std::minmax_element(
      points.begin(), points.end(), [](const RatePoint& a, const RatePoint& b) { return a.psnr < b.psnr; });
  return {lo->psnr, hi->psnr};
}

}  // namespace

BdRate bd_rate(const std::vector<RatePoint>& reference, const std::vector<RatePoint>& test) {
  BdRate out;
  const std::vector<RatePoint> ref = usable(reference), tst = usable(test);
  if (!enough(ref) || !enough(tst)) {
    out.failure = "too few points";
    return out;
  }
  const auto [ref_lo, ref_hi] = psnr_range(ref);
  const auto [tst_lo, tst_hi] = psnr_range(tst);
  out.psnr_lo = std::max(ref_lo, tst_lo);
  out.psnr_hi = std::min(ref_hi, tst_hi);
  if (!(out.psnr_hi > out.psnr_lo)) {
    out.failure = "no overlap";
    return out;
  }
  const std::optional<Cubic> fr = fit_log_rate(ref), ft = fit_log_rate(tst);
  if (!fr || !ft) {
    out.failure = "singular fit";
    return out;
  }
  const double width = out.psnr_hi - out.psnr_lo;
  const double mean_diff =
      (ft->integral(out.psnr_lo, out.psnr_hi) - fr->integral(out.psnr_lo, out.psnr_hi)) / width;
  out.percent = 100.0 * (std::exp(mean_diff) - 1.0);
  return out;
}

}  // namespace mm::bench
