#include "mmbench_floor.h"

#include <cstdio>
#include <stdexcept>
#include <vector>

#include "mmbench_timing.h"

namespace mm::bench {

void average_frames(const RgbImage& a, const RgbImage& b, RgbImage& out) {
  if (a.pixels.size() != b.pixels.size()) throw std::invalid_argument("average_frames: sizes differ");
  if (out.width != a.width || out.height != a.height) out = RgbImage(a.width, a.height);
  const std::uint8_t* __restrict pa = a.pixels.data();
  const std::uint8_t* __restrict pb = b.pixels.data();
  std::uint8_t* __restrict po = out.pixels.data();
  const std::size_t n = a.pixels.size();
  for (std::size_t i = 0; i < n; ++i) po[i] = std::uint8_t((unsigned(pa[i]) + unsigned(pb[i]) + 1u) >> 1);
}

Floor measure_floor(const RgbImage& a, const RgbImage& b, int reps) {
  RgbImage out;
  average_frames(a, b, out);  // sizes the output, so the timed runs do not allocate
  // 256 MB: several times any L3 this could run on.
  static std::vector<std::uint8_t> flush(std::size_t(256) << 20);
  unsigned checksum = 0;
  std::vector<double> cold, hot;
  for (int r = 0; r < reps; ++r) {
    for (std::size_t i = 0; i < flush.size(); i += 64) flush[i] = std::uint8_t(flush[i] + 1);
    auto t0 = Clock::now();
    average_frames(a, b, out);
    cold.push_back(ms_since(t0));
    t0 = Clock::now();
    average_frames(a, b, out);
    hot.push_back(ms_since(t0));
    checksum += out.pixels[out.pixels.size() / 2] + flush[std::size_t(r) * 64];
  }
  // Reading the output keeps the compiler from dropping the loops.
  if (checksum == 0xFFFFFFFFu) std::puts("");
  return {median(cold), median(hot)};
}

}  // namespace mm::bench
