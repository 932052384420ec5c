// What the RD benchmark measures: one point per encoder setting, grouped by
// camera path, plus the BD-rate of our codec against each peer.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "bd_rate.h"

namespace rd {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct RdPoint {
  std::string codec;             // "ours", "x265", "x264", "aom"
  std::string setting;           // e.g. "q50 t30" or "crf28"
  std::uint64_t bytes = 0;       // the whole stream file: .mmv, or the raw .265/.264/.ivf
  double kbps = kNaN;            // bits / frames * fps / 1000
  double bpp = kNaN;             // bits / (frames * width * height)
  double psnr = kNaN;            // rd::sequence_psnr against the original PNGs, dB
  double psnr_ffmpeg = kNaN;     // ffmpeg's psnr filter (second opinion), dB
  double psnr_mmdec = kNaN;      // ours only: mmdec --psnr's own figure, dB
  double encode_seconds = kNaN;  // wall time of the encoder command
  std::string note;              // e.g. "4 keys" for ours
};

struct PathResult {
  std::string path;
  int width = 0, height = 0, frames = 0;
  int supersample = 1;  // of the render
  double fps = 30;
  std::string pix_fmt;
  // The PSNR of the peers' pixel format alone: PNG -> pix_fmt -> rgb24 with no
  // compression, the ceiling no peer can exceed in this measure.
  double format_ceiling_psnr = kNaN;
  std::vector<RdPoint> points;
  std::vector<std::pair<std::string, BdRate>> bd;  // peer -> BD-rate of ours against it

  std::vector<RatePoint> curve(const std::string& codec) const {
    std::vector<RatePoint> out;
    for (const RdPoint& p : points)
      if (p.codec == codec) out.push_back({p.kbps, p.psnr});
    return out;
  }
};

}  // namespace rd
