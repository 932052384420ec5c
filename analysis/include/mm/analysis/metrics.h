// Image quality metrics for judging decoded pictures (the encoder's rate
// decisions, the tools' --psnr, tests and benchmarks): PSNR (optionally masked) and
// SSIM between a decoded frame and its reference, plus an accumulator that
// combines PSNR over a sequence the honest way (from the total squared error).
// All functions throw std::invalid_argument, naming both sizes, when the two
// images differ in size (or a buffer does not match its width and height).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mm/common/image.h"

namespace mm::analysis {

// PSNR in dB with peak 255. `rgb` comes from `mse_rgb`, the MSE over all three
// channels together (not the mean of the per-channel PSNRs). A zero error gives
// +infinity; `pixels` is how many pixels were compared, and when it is 0 every
// value is NaN.
struct Psnr {
  double r = 0, g = 0, b = 0, rgb = 0;
  double mse_rgb = 0;
  std::size_t pixels = 0;
};

// Optional mask: only pixels with mask[i] != 0 count, i = y * width + x (so the
// mask has width * height entries, otherwise std::invalid_argument).
Psnr psnr(const RgbImage& test, const RgbImage& reference, const std::vector<std::uint8_t>* mask = nullptr);

// Mean SSIM (Wang et al. 2004: 11x11 Gaussian window, sigma 1.5, K1 = 0.01,
// K2 = 0.03, L = 255), computed per channel in double precision and averaged
// over R, G and B. Unlike the reference MATLAB code (which keeps only windows
// fully inside the image) the map covers the whole image: windows are extended
// past the border by OpenCV's default BORDER_REFLECT_101 (dcb|abcd|cba).
// Identical images give 1; empty images give NaN.
double ssim(const RgbImage& test, const RgbImage& reference);

// Combines the PSNR of several frames. total() is the PSNR of the summed
// squared error over all pixels of all frames (frames weighted by their pixel
// count), which is what a sequence PSNR should be: the mean of per-frame PSNRs
// (mean_of_frame_psnr, kept for comparison) hides bad frames behind good ones
// and becomes +infinity as soon as one frame is exact. Frames with pixels == 0
// are ignored.
struct PsnrAccumulator {
  void add(const Psnr& p);
  Psnr total() const;                 // NaN values and pixels == 0 when nothing was added
  double mean_of_frame_psnr() const;  // mean of the frames' `rgb`; NaN when empty
  std::size_t frames() const { return frames_; }

 private:
  double sse_[3] = {0, 0, 0};  // per channel, recovered from each frame's dB (Psnr keeps no channel MSE)
  double sse_rgb_ = 0;         // from mse_rgb, exact
  std::size_t pixels_ = 0;
  std::size_t frames_ = 0;
  double frame_psnr_sum_ = 0;
};

// The squared error summed over every sample of two images of one size: what
// rate-distortion choices compare (PSNR is a function of it).
double squared_error(const RgbImage& a, const RgbImage& b);

// How even a sequence's quality is over time, from its frames' PSNR in frame
// order (finite values; an exact frame's +infinity is left out). A keyframe
// at 41 dB between in-betweens at 27 dB pulses on screen even when the mean
// is fine.
struct QualitySteadiness {
  double mean = 0;          // mean of the frames' PSNR
  double worst_below = 0;   // the largest amount a frame falls below `mean`, dB
  double largest_from = 0;  // the largest |PSNR - mean|, dB
  // The largest |PSNR of a frame - mean of its two neighbours' PSNR| (first
  // and last frames against their one neighbour), dB, and that frame.
  double swing = 0;
  std::size_t swing_frame = 0;
};
QualitySteadiness quality_steadiness(const std::vector<double>& frame_psnr);

}  // namespace mm::analysis
