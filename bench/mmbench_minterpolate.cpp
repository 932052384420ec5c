#include "mmbench_minterpolate.h"

#include <cstdio>
#include <stdexcept>

#include "mmbench_process.h"
#include "mmbench_timing.h"

namespace mm::bench {
namespace {

std::string command(const std::string& input, int width, int height, int spacing, const char* mode) {
  return "ffmpeg -hide_banner -v error -nostdin -f rawvideo -pix_fmt rgb24 -s " + std::to_string(width) +
         "x" + std::to_string(height) + " -r 1 -i " + quoted(input) +
         " -vf format=yuv444p,minterpolate=fps=" + std::to_string(spacing) + ":mi_mode=" + mode +
         ":scd=none,format=rgb24 -f rawvideo -pix_fmt rgb24 -";
}

// Median wall and CPU time of the command; `out` gets the last run's frames.
Timing timed_run(const std::string& cmd, int reps, int width, int height, std::vector<RgbImage>& out) {
  std::vector<std::uint8_t> bytes;
  const Timing timing = median_timing(
      reps,
      [&] {
        bytes.clear();
        if (run_command(cmd, &bytes) != 0) throw std::runtime_error("mmbench: failed: " + cmd);
      },
      true);
  out = split_raw(bytes, width, height);
  return timing;
}

}  // namespace

Measurement measure_minterpolate(const testing::MuseumArc& arc, const std::string& path,
                                 const std::string& dir, int reps, double floor_ms) {
  const RgbImage& a = arc.frames.front().color;
  const RgbImage& b = arc.frames.back().color;
  const int spacing = int(arc.frames.size()) - 1;
  const std::string input = dir + "/minterpolate_in.rgb";
  write_raw(input, {&a, &b, &b});

  std::vector<RgbImage> frames, unused;
  const Timing mci =
      timed_run(command(input, a.width, a.height, spacing, "mci"), reps, a.width, a.height, frames);
  const Timing dup =
      timed_run(command(input, a.width, a.height, spacing, "dup"), reps, a.width, a.height, unused);
  if (int(frames.size()) < spacing)
    throw std::runtime_error("mmbench: minterpolate made " + std::to_string(frames.size()) +
                             " frames, expected " + std::to_string(spacing + 1));
  // Output frame 0 is keyframe A through the YUV round trip: if it is not
  // close, the frames are not where this code takes them from.
  ErrorSum first;
  first.add(frames[0], a);
  if (first.psnr_db() < 40)
    std::printf("WARNING: %s %dx%d: minterpolate's frame 0 is %.1f dB from keyframe A (frames misplaced?)\n",
                path.c_str(), a.width, a.height, first.psnr_db());

  Measurement m;
  m.method = "minterpolate";
  m.path = path;
  m.width = a.width;
  m.height = a.height;
  m.floor_ms = floor_ms;
  for (int k = 1; k < spacing; ++k) m.error.add(frames[std::size_t(k)], arc.frames[std::size_t(k)].color);
  m.decode_ms = mci.wall_ms / double(spacing - 1);
  m.cpu_ms = mci.cpu_ms / double(spacing - 1);
  m.net_ms = (mci.wall_ms - dup.wall_ms) / double(spacing - 1);
  return m;
}

}  // namespace mm::bench
