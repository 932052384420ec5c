#include "rd_frames.h"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace rd {

Frames read_images(const std::vector<std::filesystem::path>& files) {
  Frames frames;
  frames.reserve(files.size());
  for (const std::filesystem::path& file : files) {
    const cv::Mat bgr = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    if (bgr.empty()) throw std::runtime_error(file.string() + ": cannot read the image");
    if (bgr.type() != CV_8UC3)
      throw std::runtime_error(file.string() + ": not 8-bit RGB (OpenCV type " + std::to_string(bgr.type()) +
                               ")");
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    frames.push_back(rgb);
  }
  return frames;
}

Frames read_raw_rgb24(const std::filesystem::path& file, int width, int height, std::size_t count) {
  const std::size_t frame_bytes = std::size_t(width) * std::size_t(height) * 3;
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) throw std::runtime_error(file.string() + ": " + ec.message());
  if (size != frame_bytes * count)
    throw std::runtime_error(file.string() + ": " + std::to_string(size) + " bytes, expected " +
                             std::to_string(count) + " rgb24 frames of " + std::to_string(width) + "x" +
                             std::to_string(height) + " (" + std::to_string(frame_bytes * count) + " bytes)");
  std::ifstream in(file, std::ios::binary);
  Frames frames;
  frames.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    cv::Mat frame(height, width, CV_8UC3);
    if (!in.read(reinterpret_cast<char*>(frame.data), std::streamsize(frame_bytes)))
      throw std::runtime_error(file.string() + ": read failed at frame " + std::to_string(i));
    frames.push_back(frame);
  }
  return frames;
}

double sequence_psnr(const Frames& test, const Frames& reference) {
  if (test.size() != reference.size())
    throw std::invalid_argument("sequence_psnr: " + std::to_string(test.size()) + " frames against " +
                                std::to_string(reference.size()));
  std::uint64_t sse = 0, samples = 0;
  for (std::size_t f = 0; f < test.size(); ++f) {
    const cv::Mat& a = test[f];
    const cv::Mat& b = reference[f];
    if (a.size() != b.size() || a.type() != CV_8UC3 || b.type() != CV_8UC3)
      throw std::invalid_argument("sequence_psnr: frame " + std::to_string(f) + " is " +
                                  std::to_string(a.cols) + "x" + std::to_string(a.rows) + ", reference " +
                                  std::to_string(b.cols) + "x" + std::to_string(b.rows));
    const std::size_t row_samples = std::size_t(a.cols) * 3;
    for (int y = 0; y < a.rows; ++y) {
      const std::uint8_t* pa = a.ptr<std::uint8_t>(y);
      const std::uint8_t* pb = b.ptr<std::uint8_t>(y);
      for (std::size_t i = 0; i < row_samples; ++i) {
        const int d = int(pa[i]) - int(pb[i]);
        sse += std::uint64_t(d * d);
      }
      samples += row_samples;
    }
  }
  if (samples == 0) return std::numeric_limits<double>::quiet_NaN();
  if (sse == 0) return std::numeric_limits<double>::infinity();
  const double mse = double(sse) / double(samples);
  return 10.0 * std::log10(255.0 * 255.0 / mse);
}

}  // namespace rd
