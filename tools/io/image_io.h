// Image files through OpenImageIO. Only the tools layer sees OpenImageIO; the
// libraries below take and give mm::RgbImage / mm::DepthImage.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mm/common/image.h"

namespace mm::io {

// Any failure: the message starts with the file's path.
class ImageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Width and height from the file's header, without decoding it.
std::pair<int, int> image_size(const std::filesystem::path& path);

// Any image OpenImageIO reads, as 8-bit RGB: grey is expanded, alpha dropped,
// other bit depths converted by OpenImageIO's rules (rounding to nearest).
RgbImage read_rgb8(const std::filesystem::path& path);
// The same, and the alpha channel (the last of 2 or 4 channels) as width *
// height bytes into `alpha`; false (alpha empty) if the image has none.
bool read_rgba8(const std::filesystem::path& path, RgbImage& rgb, std::vector<std::uint8_t>& alpha);

// A depth map, values as stored (no sky handling here). Float images: the
// first channel named Z, ViewLayer.Depth.Z, RenderLayer.Depth.Z or Depth.Z,
// else the only channel. Integer images (16-bit PNG): raw integer units.
DepthImage read_depth(const std::filesystem::path& path);

// Writers go through a temporary file in the same directory and rename it
// into place, so an interrupted run never leaves a partial file behind.
void write_png(const std::filesystem::path& path, const RgbImage& image);
// An RGBA PNG: `alpha` holds width * height values.
void write_png(const std::filesystem::path& path, const RgbImage& image,
               const std::vector<std::uint8_t>& alpha);
void write_depth_exr(const std::filesystem::path& path, const DepthImage& depth);

// Writes `text` or `bytes` to `path` atomically, the same way.
void write_text_file(const std::filesystem::path& path, const std::string& text);
void write_binary_file(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes);

// Reads a whole file; ImageError naming the file if it cannot.
std::vector<std::uint8_t> read_binary_file(const std::filesystem::path& path);

}  // namespace mm::io
