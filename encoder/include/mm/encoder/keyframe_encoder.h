// Keyframe encoding: the two keyframe codecs of the stream (see the decoder's
// keyframe_decoder.h and spec.md).
//   codec 0, lossless: g = G, r = R - G, b = B - G (mod 256), MED prediction
//     per plane, residual planes g, r, b in one zstd frame that declares its
//     content size (ZSTD_compress at `zstd_level`).
//   codec 1, lossy: RGB -> YCgCo 4:4:4 8 bit, one AV1 intra frame from libaom
//     (profile 1, AOM_USAGE_ALL_INTRA, AOM_Q), matrix_coefficients 8, full
//     range, BT.709 primaries, sRGB transfer; the payload is the temporal
//     unit libaom writes (temporal delimiter, sequence header, frame).
#pragma once

#include <cstdint>
#include <vector>

#include "mm/common/image.h"

namespace mm::enc {

struct KeyframeSettings {
  bool lossless = true;  // codec 0 when true, codec 1 (AV1) otherwise
  int quality = 80;      // AV1: 0 (worst) .. 100 (best), see av1_cq_level
  int speed = 6;         // AV1: libaom cpu-used, clamped to what the usage allows (0..9 all-intra)
  int zstd_level = 19;   // lossless: zstd compression level
};

struct EncodedKeyframe {
  std::uint8_t codec = 0;  // mm::core::kKeyframeLossless or mm::core::kKeyframeAv1
  std::vector<std::uint8_t> payload;
  std::vector<std::uint8_t> alpha;  // streams with alpha: the coded mask (bs::encode_alpha_mask)
};

// Throws std::invalid_argument when the image is empty or its pixel buffer does
// not match its size, std::runtime_error with a clear message on libaom/zstd
// failure.
EncodedKeyframe encode_keyframe(const RgbImage& image, const KeyframeSettings& settings);

// The residual planes of the lossless codec before zstd: g, r, b, each
// width * height bytes, rows top to bottom (exposed for tests).
std::vector<std::uint8_t> lossless_residuals(const RgbImage& image);

// libaom's cq-level for a quality: round(63 - quality * 63 / 100) with
// quality clamped to [0, 100] (so 100 -> 0, 80 -> 13, 40 -> 38, 0 -> 63).
int av1_cq_level(int quality);

// The encoder's RGB -> YCgCo (not normative): Y = floor((R + 2G + B) / 4 + 0.5),
// Cg = floor((2G - R - B) / 4 + 0.5) + 128, Co = floor((R - B) / 2 + 0.5) + 128,
// clamped to [0, 255]. `ycgco` receives the three planes Y, Cg, Co.
void rgb_to_ycgco(const RgbImage& image, std::vector<std::uint8_t>& ycgco);

}  // namespace mm::enc
