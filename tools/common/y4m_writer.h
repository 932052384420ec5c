// YUV4MPEG2 output of RGB frames, for piping decoded sequences into tools
// that read .y4m (ffmpeg, players, quality meters).
#pragma once

#include <cstdint>
#include <cstdio>
#include <vector>

#include "mm/common/image.h"

namespace mm::cli {

// Writes a YUV4MPEG2 stream, 8-bit 4:4:4, limited ("studio") range BT.709
// Y'CbCr. The stream header goes out with the first frame:
//   YUV4MPEG2 W<w> H<h> F<num>:<den> Ip A1:1 C444 XCOLORRANGE=LIMITED\n
// and each frame is "FRAME\n" followed by full-size Y, Cb and Cr planes.
// Any width and height >= 1 work (4:4:4 has no subsampling). The writer does
// not own `out` and neither flushes nor closes it.
class Y4mWriter {
 public:
  Y4mWriter(std::FILE* out, int width, int height, int fps_num, int fps_den);

  // Converts and writes one frame. Returns false, writing nothing more, if
  // the image does not have the stream's size, if the stream parameters are
  // invalid (non-positive), or if any write fails; after a failure every
  // later call returns false as well.
  bool write_frame(const RgbImage& rgb);

 private:
  std::FILE* out_;
  int width_, height_, fps_num_, fps_den_;
  bool header_written_ = false;
  bool failed_ = false;
  std::vector<std::uint8_t> planes_;  // Y, Cb, Cr of one frame, reused
};

// The conversion write_frame() uses, exposed for tests: 8-bit R'G'B' (full
// range) to 8-bit limited-range BT.709 Y'CbCr, rounded to nearest.
struct Ycbcr {
  std::uint8_t y, cb, cr;
};
Ycbcr rgb_to_bt709_limited(std::uint8_t r, std::uint8_t g, std::uint8_t b);

}  // namespace mm::cli
