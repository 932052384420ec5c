#include "common/y4m_writer.h"

#include <cstddef>
#include <string>

namespace mm::cli {

// BT.709 with Kr = 0.2126, Kb = 0.0722 (so Kg = 1 - Kr - Kb = 0.7152). The
// 8-bit sRGB values are taken as BT.709 R'G'B' as they are (no change of
// transfer function; the primaries are the same). With E'R, E'G, E'B = R/255,
// G/255, B/255:
//   E'Y  = Kr E'R + Kg E'G + Kb E'B
//   E'Cb = (E'B - E'Y) / (2 (1 - Kb)) = (9278 B - 2126 R - 7152 G) / (18556 * 255)
//   E'Cr = (E'R - E'Y) / (2 (1 - Kr)) = (7874 R - 7152 G - 722 B) / (15748 * 255)
// and the 8-bit limited-range codes are
//   Y  = 16 + 219 E'Y   (16..235)
//   Cb = 128 + 224 E'Cb (16..240), Cr likewise.
// Everything is exact integer arithmetic on these rationals (the constants
// in units of 1/10000), rounded half up once at the end. Grey (R = G = B)
// gives Cb = Cr = 128 exactly since 9278 - 2126 - 7152 = 7874 - 7152 - 722 = 0.
namespace {

constexpr std::int64_t kKr = 2126, kKg = 7152, kKb = 722, kOne = 10000;
static_assert(kKr + kKg + kKb == kOne);

// round(n / d) for d > 0 and n >= 0, halves rounded up.
constexpr std::int64_t div_round(std::int64_t n, std::int64_t d) {
  return (n + d / 2) / d;
}

constexpr std::int64_t kYDen = kOne * 255;               // 219 * (Kr R + ...) / (10000 * 255)
constexpr std::int64_t kCbDen = 2 * (kOne - kKb) * 255;  // 18556 * 255
constexpr std::int64_t kCrDen = 2 * (kOne - kKr) * 255;  // 15748 * 255

}  // namespace

Ycbcr rgb_to_bt709_limited(std::uint8_t r8, std::uint8_t g8, std::uint8_t b8) {
  const std::int64_t r = r8, g = g8, b = b8;
  const std::int64_t y_num = 219 * (kKr * r + kKg * g + kKb * b);            // >= 0
  const std::int64_t cb_num = 224 * ((kOne - kKb) * b - kKr * r - kKg * g);  // |.| < 128 * kCbDen
  const std::int64_t cr_num = 224 * ((kOne - kKr) * r - kKg * g - kKb * b);  // |.| < 128 * kCrDen
  // The offsets are added before rounding so the numerators are never
  // negative and rounding is the same (half up) on both sides of 128.
  const std::int64_t y = 16 + div_round(y_num, kYDen);
  const std::int64_t cb = div_round(128 * kCbDen + cb_num, kCbDen);
  const std::int64_t cr = div_round(128 * kCrDen + cr_num, kCrDen);
  return {std::uint8_t(y), std::uint8_t(cb), std::uint8_t(cr)};
}

Y4mWriter::Y4mWriter(std::FILE* out, int width, int height, int fps_num, int fps_den)
    : out_(out), width_(width), height_(height), fps_num_(fps_num), fps_den_(fps_den) {}

bool Y4mWriter::write_frame(const RgbImage& rgb) {
  if (failed_) return false;
  const bool valid = out_ != nullptr && width_ > 0 && height_ > 0 && fps_num_ > 0 && fps_den_ > 0;
  const std::size_t count = valid ? std::size_t(width_) * std::size_t(height_) : 0;
  if (!valid || rgb.width != width_ || rgb.height != height_ || rgb.pixels.size() != count * 3) {
    return false;  // a bad call, not a broken stream: later frames may still go out
  }

  if (!header_written_) {
    const std::string header = "YUV4MPEG2 W" + std::to_string(width_) + " H" + std::to_string(height_) +
                               " F" + std::to_string(fps_num_) + ":" + std::to_string(fps_den_) +
                               " Ip A1:1 C444 XCOLORRANGE=LIMITED\n";
    if (std::fwrite(header.data(), 1, header.size(), out_) != header.size()) {
      failed_ = true;
      return false;
    }
    header_written_ = true;
  }

  planes_.resize(count * 3);
  std::uint8_t* y_plane = planes_.data();
  std::uint8_t* cb_plane = y_plane + count;
  std::uint8_t* cr_plane = cb_plane + count;
  const std::uint8_t* in = rgb.pixels.data();
  for (std::size_t i = 0; i < count; ++i, in += 3) {
    const Ycbcr c = rgb_to_bt709_limited(in[0], in[1], in[2]);
    y_plane[i] = c.y;
    cb_plane[i] = c.cb;
    cr_plane[i] = c.cr;
  }

  static constexpr char kFrame[] = "FRAME\n";
  constexpr std::size_t kFrameLen = sizeof kFrame - 1;
  if (std::fwrite(kFrame, 1, kFrameLen, out_) != kFrameLen ||
      std::fwrite(planes_.data(), 1, planes_.size(), out_) != planes_.size()) {
    failed_ = true;
    return false;
  }
  return true;
}

}  // namespace mm::cli
