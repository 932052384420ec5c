// Keyframe decoding (spec.md, keyframe codecs): a keyframe is an 8-bit RGB
// image stored by one of two codecs, named by a byte in the stream.
//   0  lossless: colour transform g = G, r = R - G, b = B - G (mod 256), each
//      plane predicted with the LOCO-I / JPEG-LS MED predictor, the residual
//      planes g, r, b concatenated and stored as exactly one zstd frame.
//   1  lossy: one AV1 intra frame (Low Overhead Bitstream Format, profile 1,
//      4:4:4, 8 bit, YCgCo, full range), decoded with dav1d and turned back
//      into RGB with the integer inverse YCgCo of the spec.
// The decoder checks every constraint of the spec and fails cleanly (no
// exceptions thrown by this code, no out-of-bounds access) on arbitrary bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "mm/common/image.h"

namespace mm::core {

inline constexpr std::uint8_t kKeyframeLossless = 0, kKeyframeAv1 = 1;

// The MED predictor of the lossless codec from a = left, b = above and
// c = above-left: min(a, b) when c >= max(a, b), max(a, b) when c <= min(a, b),
// a + b - c otherwise (which lies in [min, max]).
inline std::uint8_t med(std::uint8_t a, std::uint8_t b, std::uint8_t c) {
  const std::uint8_t lo = a < b ? a : b, hi = a < b ? b : a;
  if (c >= hi) return lo;
  if (c <= lo) return hi;
  return static_cast<std::uint8_t>(a + b - c);
}

// The prediction of sample (i, j) (column i, row j) of a width-wide plane
// whose samples before (i, j) in raster order are known, with the edge rules:
// sample (0, 0) predicts 0, the rest of the first row predicts from the left,
// the rest of the first column from above, every other sample uses med().
inline std::uint8_t med_predict(const std::uint8_t* plane, std::size_t width, std::size_t i, std::size_t j) {
  if (j == 0) return i == 0 ? 0 : plane[i - 1];
  const std::uint8_t* row = plane + j * width;
  const std::uint8_t* above = row - width;
  if (i == 0) return above[0];
  return med(row[i - 1], above[i], above[i - 1]);
}

// Inverts the lossless codec's prediction and colour transform: `residuals`
// holds the three residual planes (g, r, b, each width * height bytes, rows
// top to bottom); `out` becomes the width x height RGB image.
void lossless_reconstruct(const std::uint8_t* residuals, int width, int height, RgbImage& out);

// Decodes a keyframe payload into `out` (resized to width x height). On
// failure returns false, leaves `out` unchanged and sets `error` to a message
// saying what is wrong (e.g. "lossless keyframe: zstd frame declares 1000
// bytes, expected 921600"). `threads` is the number of dav1d worker threads
// for codec 1 (clamped to [1, 256]); the output does not depend on it.
bool decode_keyframe(std::uint8_t codec, const std::uint8_t* data, std::size_t size, int width, int height,
                     RgbImage& out, std::string& error, int threads = 1);

}  // namespace mm::core
