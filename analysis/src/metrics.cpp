#include "mm/analysis/metrics.h"

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace mm::analysis {

namespace {

constexpr double kPeak = 255.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string size_of(const RgbImage& img) {
  return std::to_string(img.width) + "x" + std::to_string(img.height);
}

void check_sizes(const char* what, const RgbImage& test, const RgbImage& reference) {
  const auto buffer_ok = [](const RgbImage& img) {
    return img.width >= 0 && img.height >= 0 &&
           img.pixels.size() == std::size_t(img.width) * std::size_t(img.height) * 3;
  };
  if (test.width != reference.width || test.height != reference.height || !buffer_ok(test) ||
      !buffer_ok(reference)) {
    throw std::invalid_argument(std::string(what) + ": test image is " + size_of(test) + " (" +
                                std::to_string(test.pixels.size()) + " bytes) but reference is " +
                                size_of(reference) + " (" + std::to_string(reference.pixels.size()) +
                                " bytes)");
  }
}

// A read-only view of the image buffer, no copy. OpenCV has no const Mat, so
// the const_cast is only ever used for reading.
cv::Mat wrap(const RgbImage& img) {
  return cv::Mat(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.pixels.data()));
}

double db_from_mse(double mse) {
  if (std::isnan(mse)) return kNaN;
  if (mse == 0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(kPeak * kPeak / mse);
}

// Inverse of db_from_mse (+inf -> 0), for the accumulator.
double mse_from_db(double db) {
  return kPeak * kPeak * std::pow(10.0, -db / 10.0);
}

}  // namespace

Psnr psnr(const RgbImage& test, const RgbImage& reference, const std::vector<std::uint8_t>* mask) {
  check_sizes("mm::analysis::psnr", test, reference);
  const std::size_t n = std::size_t(test.width) * std::size_t(test.height);
  if (mask && mask->size() != n) {
    throw std::invalid_argument("mm::analysis::psnr: mask has " + std::to_string(mask->size()) +
                                " entries but the images are " + size_of(test));
  }
  cv::Mat m;  // empty: every pixel counts
  if (mask && n > 0) m = cv::Mat(test.height, test.width, CV_8UC1, const_cast<std::uint8_t*>(mask->data()));

  Psnr out;
  out.pixels = m.empty() ? n : std::size_t(cv::countNonZero(m));
  if (out.pixels == 0) {
    out.r = out.g = out.b = out.rgb = out.mse_rgb = kNaN;
    return out;
  }
  // Per-channel sums of squared differences: OpenCV accumulates 8-bit L2SQR
  // in int blocks small enough not to overflow and returns a double, so the
  // sums are exact integers up to 2^53.
  cv::Mat t[3], r[3];
  cv::split(wrap(test), t);
  cv::split(wrap(reference), r);
  double sse[3];
  for (int c = 0; c < 3; ++c) sse[c] = cv::norm(t[c], r[c], cv::NORM_L2SQR, m);

  const double count = double(out.pixels);
  out.r = db_from_mse(sse[0] / count);
  out.g = db_from_mse(sse[1] / count);
  out.b = db_from_mse(sse[2] / count);
  out.mse_rgb = (sse[0] + sse[1] + sse[2]) / (3.0 * count);
  out.rgb = db_from_mse(out.mse_rgb);
  return out;
}

double ssim(const RgbImage& test, const RgbImage& reference) {
  check_sizes("mm::analysis::ssim", test, reference);
  if (test.width == 0 || test.height == 0) return kNaN;

  // Scalar::all: a plain double is Scalar(c, 0, 0, 0), which MatExpr only broadcasts to all
  // channels with a run-time warning that this may change (opencv/opencv#16739).
  const cv::Scalar c1 = cv::Scalar::all((0.01 * kPeak) * (0.01 * kPeak));
  const cv::Scalar c2 = cv::Scalar::all((0.03 * kPeak) * (0.03 * kPeak));
  const auto blur = [](const cv::Mat& src) {
    cv::Mat dst;
    cv::GaussianBlur(src, dst, cv::Size(11, 11), 1.5, 1.5, cv::BORDER_REFLECT_101);
    return dst;
  };

  // All three channels at once: every operation below is per channel.
  cv::Mat x, y;
  wrap(test).convertTo(x, CV_64FC3);
  wrap(reference).convertTo(y, CV_64FC3);
  const cv::Mat mu_x = blur(x), mu_y = blur(y);
  const cv::Mat mu_xx = mu_x.mul(mu_x), mu_yy = mu_y.mul(mu_y), mu_xy = mu_x.mul(mu_y);
  const cv::Mat var_x = blur(x.mul(x)) - mu_xx;
  const cv::Mat var_y = blur(y.mul(y)) - mu_yy;
  const cv::Mat cov_xy = blur(x.mul(y)) - mu_xy;

  cv::Mat num = (2 * mu_xy + c1).mul(2 * cov_xy + c2);
  cv::Mat den = (mu_xx + mu_yy + c1).mul(var_x + var_y + c2);
  cv::Mat map;
  cv::divide(num, den, map);
  const cv::Scalar mean = cv::mean(map);
  return (mean[0] + mean[1] + mean[2]) / 3.0;
}

void PsnrAccumulator::add(const Psnr& p) {
  if (p.pixels == 0) return;
  const double count = double(p.pixels);
  sse_[0] += mse_from_db(p.r) * count;
  sse_[1] += mse_from_db(p.g) * count;
  sse_[2] += mse_from_db(p.b) * count;
  sse_rgb_ += p.mse_rgb * 3.0 * count;
  pixels_ += p.pixels;
  frame_psnr_sum_ += p.rgb;
  ++frames_;
}

Psnr PsnrAccumulator::total() const {
  Psnr out;
  out.pixels = pixels_;
  if (pixels_ == 0) {
    out.r = out.g = out.b = out.rgb = out.mse_rgb = kNaN;
    return out;
  }
  const double count = double(pixels_);
  out.r = db_from_mse(sse_[0] / count);
  out.g = db_from_mse(sse_[1] / count);
  out.b = db_from_mse(sse_[2] / count);
  out.mse_rgb = sse_rgb_ / (3.0 * count);
  out.rgb = db_from_mse(out.mse_rgb);
  return out;
}

double PsnrAccumulator::mean_of_frame_psnr() const {
  return frames_ == 0 ? kNaN : frame_psnr_sum_ / double(frames_);
}

double squared_error(const RgbImage& a, const RgbImage& b) {
  if (a.width != b.width || a.height != b.height) throw std::invalid_argument("squared_error: sizes differ");
  double s = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const double d = double(a.pixels[i]) - double(b.pixels[i]);
    s += d * d;
  }
  return s;
}

QualitySteadiness quality_steadiness(const std::vector<double>& frame_psnr) {
  std::vector<std::size_t> finite;  // indices of the frames that count
  for (std::size_t i = 0; i < frame_psnr.size(); ++i)
    if (std::isfinite(frame_psnr[i])) finite.push_back(i);
  QualitySteadiness q;
  if (finite.empty()) return q;
  for (std::size_t i : finite) q.mean += frame_psnr[i];
  q.mean /= double(finite.size());
  for (std::size_t k = 0; k < finite.size(); ++k) {
    const double p = frame_psnr[finite[k]];
    q.worst_below = std::max(q.worst_below, q.mean - p);
    q.largest_from = std::max(q.largest_from, std::abs(p - q.mean));
    if (finite.size() < 2) continue;
    const double before = k > 0 ? frame_psnr[finite[k - 1]] : frame_psnr[finite[k + 1]];
    const double after = k + 1 < finite.size() ? frame_psnr[finite[k + 1]] : before;
    const double swing = std::abs(p - (before + after) / 2);
    if (swing > q.swing) {
      q.swing = swing;
      q.swing_frame = finite[k];
    }
  }
  return q;
}

}  // namespace mm::analysis
