// The codecs the RD benchmark compares and how one point of each is made and
// measured: ours through mmenc/mmdec, the peers through ffmpeg, every one
// rated by its stream file's size and measured by rd::sequence_psnr against
// the same original PNGs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "rd_point.h"
#include "rd_scene.h"

namespace rd {

struct Tools {
  std::filesystem::path mmenc, mmdec;
  std::string ffmpeg;
};

// What every measurement of one path shares.
struct Job {
  const Scene& scene;
  const Tools& tools;
  std::string pix_fmt;  // the peers' input pixel format (yuv420p or yuv444p)
  double fps = 30;
  bool keep = false;  // keep decoded frames (otherwise deleted once measured)
};

// Our codec's points: AV1 keyframe quality (mmenc --quality) rises together
// with the adaptive keyframe placement's in-between target (--psnr-target):
// better keyframes are only worth their bits if the in-betweens made from
// them are kept closer together too.
struct OursSetting {
  int quality = 80;
  double psnr_target = 35;
};
std::vector<OursSetting> ours_ladder();

// A peer: an ffmpeg encoder swept over its constant-quality parameter.
struct Peer {
  std::string name;      // "x265"
  std::string options;   // encoder options, without the quality value
  std::string crf_flag;  // "-crf"
  std::vector<int> crfs;
  std::string muxer, extension;  // a raw bitstream: hevc/.265, h264/.264, ivf/.ivf
};
std::vector<Peer> all_peers();

// Picks `n` settings spread evenly over `ladder` (both ends kept); all of it
// when n <= 0 or n >= its size.
template <class T>
std::vector<T> spread(const std::vector<T>& ladder, int n) {
  if (n <= 0 || std::size_t(n) >= ladder.size()) return ladder;
  if (n == 1) return {ladder[ladder.size() / 2]};
  std::vector<T> out;
  for (int i = 0; i < n; ++i)
    out.push_back(ladder[std::size_t((double(i) * double(ladder.size() - 1)) / double(n - 1) + 0.5)]);
  return out;
}

// Encodes and measures one point in `work` (created). Throw on any failure.
RdPoint measure_ours(const Job& job, const OursSetting& setting, const std::filesystem::path& work);
RdPoint measure_peer(const Job& job, const Peer& peer, int crf, const std::filesystem::path& work);

// The PSNR of the pixel format alone (PNG -> job.pix_fmt -> rgb24 through
// ffmpeg, nothing encoded), after checking that ffmpeg reads the PNGs exactly
// as cv::imread does (otherwise the comparison would be unfair; throws).
double format_ceiling(const Job& job, const std::filesystem::path& work);

}  // namespace rd
