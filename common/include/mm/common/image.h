// Images as plain row-major arrays: the layers above share these so no
// conversion is needed between the renderer, the reader and the encoder.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace mm {

// 8-bit RGB, interleaved, rows top to bottom, no padding.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;

  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h) * 3, 0) {}
  std::uint8_t* at(int x, int y) { return &pixels[(size_t(y) * size_t(width) + size_t(x)) * 3]; }
  const std::uint8_t* at(int x, int y) const { return &pixels[(size_t(y) * size_t(width) + size_t(x)) * 3]; }
};

// Planar depth (distance along the optical axis), one float per pixel.
// Background/sky is +infinity once a frame has been read; see kSkyDepth.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> values;

  DepthImage() = default;
  DepthImage(int w, int h) : width(w), height(h), values(size_t(w) * size_t(h), 0.0f) {}
  float& at(int x, int y) { return values[size_t(y) * size_t(width) + size_t(x)]; }
  float at(int x, int y) const { return values[size_t(y) * size_t(width) + size_t(x)]; }
};

inline constexpr float kSkyDepth = std::numeric_limits<float>::infinity();

// A pixel that is not part of the object (sprite input: alpha 0). The
// encoder never tracks it nor puts it in a block, and codes it as outside
// the keyframe's alpha mask.
inline constexpr float kTransparentDepth = std::numeric_limits<float>::quiet_NaN();
inline bool is_transparent(float depth) {
  return depth != depth;  // NaN
}

}  // namespace mm
