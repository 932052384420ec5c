// Frames as the RD benchmark compares them, and its one quality measure.
// Every codec's output ends up here the same way: our decoder's PNGs and the
// peers' streams decoded by ffmpeg to rgb24 are compared with the original
// renders by the same function, so no codec is measured by its own tools.
#pragma once

#include <cstddef>
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

namespace rd {

// One cv::Mat per frame, CV_8UC3, channels in R, G, B order.
using Frames = std::vector<cv::Mat>;

// Reads 8-bit, 3-channel images (PNG) with cv::imread into R, G, B order.
// Throws std::runtime_error naming the file if it cannot be read or is not
// 8-bit RGB (16-bit or alpha would be converted differently by ffmpeg).
Frames read_images(const std::vector<std::filesystem::path>& files);

// Reads a raw rgb24 file (ffmpeg -f rawvideo -pix_fmt rgb24) that must hold
// exactly `count` frames of width x height; throws otherwise, so a decoder
// that drops or duplicates frames cannot go unnoticed.
Frames read_raw_rgb24(const std::filesystem::path& file, int width, int height, std::size_t count);

// RGB PSNR of a whole sequence: 10 log10(255^2 / MSE) with the MSE taken
// over the squared errors summed over all frames, all pixels and all three
// channels (not a mean of per-frame PSNRs, which hides bad frames behind good
// ones). +infinity when identical. Throws std::invalid_argument if the frame
// counts or any frame's size differ.
double sequence_psnr(const Frames& test, const Frames& reference);

}  // namespace rd
