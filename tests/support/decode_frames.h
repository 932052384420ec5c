// Every frame of a stream as the public decoder shows it, for tests that
// compare decoded pictures with the encoder's or a renderer's.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "mm/common/image.h"
#include "mmdec/mmdec.h"

namespace mm::testing {

// The frames in order, or those before the first error (then in `error`).
inline std::vector<RgbImage> decode_all_frames(const std::vector<std::uint8_t>& bytes, std::string& error,
                                               int threads = 1) {
  MmdecContext* ctx = nullptr;
  MmdecSettings s;
  mmdec_default_settings(&s);
  s.n_threads = threads;
  std::vector<RgbImage> frames;
  if (mmdec_open(&ctx, bytes.data(), bytes.size(), &s) < 0) {
    error = ctx ? mmdec_last_error(ctx) : "mmdec_open failed";
    mmdec_close(&ctx);
    return frames;
  }
  MmdecStreamInfo info;
  mmdec_get_info(ctx, &info);
  for (std::uint32_t i = 0; i < info.frame_count; ++i) {
    MmdecPicture p;
    if (mmdec_decode_frame(ctx, i, &p) < 0) {
      error = mmdec_last_error(ctx);
      break;
    }
    RgbImage img(int(p.width), int(p.height));
    for (std::uint32_t y = 0; y < p.height; ++y)
      std::copy_n(p.data + std::ptrdiff_t(y) * p.stride, 3 * std::size_t(p.width),
                  img.pixels.begin() + std::ptrdiff_t(3 * y * p.width));
    frames.push_back(std::move(img));
    mmdec_picture_unref(&p);
  }
  mmdec_close(&ctx);
  return frames;
}

}  // namespace mm::testing
