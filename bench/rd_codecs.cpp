#include "rd_codecs.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "rd_ffmpeg.h"
#include "rd_frames.h"
#include "rd_shell.h"

namespace rd {
namespace {

namespace fs = std::filesystem;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// Rate from the stream file's size, whole file included (for ours: every
// chunk, index and checksum of the .mmv; for the peers: the raw bitstream,
// plus the IVF file and frame headers for aom, 32 + 12 bytes per frame).
void set_rate(RdPoint& p, const fs::path& stream, const Job& job) {
  p.bytes = fs::file_size(stream);
  const double frames = double(job.scene.reference.size());
  const double pixels = double(job.scene.reference.front().total());
  const double bits = double(p.bytes) * 8;
  p.kbps = bits / frames * job.fps / 1000;
  p.bpp = bits / (frames * pixels);
}

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  return nlohmann::json::parse(in);
}

void remove_unless_kept(const Job& job, const fs::path& p) {
  if (!job.keep) fs::remove_all(p);
}

int width(const Job& job) {
  return job.scene.reference.front().cols;
}
int height(const Job& job) {
  return job.scene.reference.front().rows;
}

}  // namespace

std::vector<OursSetting> ours_ladder() {
  // Explored at 640x360: quality 5..95 moves the keyframes from ~25 to
  // ~47 dB, but the in-betweens (most frames) saturate (slide ~31.4 dB, orbit
  // ~27.6, dolly and pan ~28.3 on aliased renders) where interpolation, not
  // keyframe quality, limits them, so the top points mostly show that
  // ceiling. Denser keyframes (--keyint 4 or 8) were no better at equal rate;
  // a larger --threshold saves little map rate for its PSNR loss. Targets
  // above what a path allows fall back to mmenc's --psnr-drop rule.
  return {{5, 24}, {20, 26}, {35, 28}, {50, 30}, {65, 32}, {80, 34}, {95, 36}};
}

std::vector<Peer> all_peers() {
  const std::vector<int> x26x = {15, 21, 27, 33, 39, 45, 51};
  return {
      {"x265", "-c:v libx265 -preset medium -x265-params log-level=error", "-crf", x26x, "hevc", "265"},
      {"x264", "-c:v libx264 -preset medium", "-crf", x26x, "h264", "264"},
      {"aom",
       "-c:v libaom-av1 -cpu-used 6 -row-mt 1 -threads 2 -b:v 0",
       "-crf",
       {15, 23, 31, 39, 47, 55, 63},
       "ivf",
       "ivf"},
  };
}

RdPoint measure_ours(const Job& job, const OursSetting& setting, const fs::path& work) {
  fs::create_directories(work);
  const std::string tag = "q" + std::to_string(setting.quality) + "_t" + number(setting.psnr_target);
  const fs::path stream = work / (tag + ".mmv"), stats = work / (tag + ".stats.json");
  const fs::path psnr_json = work / (tag + ".psnr.json"), y4m = work / (tag + ".y4m");
  const fs::path frames_dir = work / (tag + "_frames");
  RdPoint p;
  p.codec = "ours";
  p.setting = "q" + std::to_string(setting.quality) + " t" + number(setting.psnr_target);

  p.encode_seconds = run(quote(job.tools.mmenc) + " " + quote(job.scene.transforms) + " -o " + quote(stream) +
                         " --stats " + quote(stats) + " -q --quality " + std::to_string(setting.quality) +
                         " --psnr-target " + number(setting.psnr_target));
  fs::remove_all(frames_dir);  // no stale frames from an earlier run can be measured
  run(quote(job.tools.mmdec) + " " + quote(stream) + " -q -o " + quote(frames_dir) + " --y4m " + quote(y4m) +
      " --psnr " + quote(job.scene.transforms) + " --json " + quote(psnr_json));
  set_rate(p, stream, job);

  std::vector<fs::path> files;
  for (std::size_t i = 0; i < job.scene.reference.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.png", i);
    files.push_back(frames_dir / name);
  }
  p.psnr = sequence_psnr(read_images(files), job.scene.reference);
  p.psnr_mmdec = read_json(psnr_json).at("psnr").get<double>();
  // mmdec's Y4M is 4:4:4 BT.709 limited range, which ffmpeg cannot tell from
  // the file (it would assume BT.601): say so before it converts to RGB.
  p.psnr_ffmpeg = ffmpeg_psnr(job.tools.ffmpeg, "-i " + quote(y4m), "scale=in_color_matrix=bt709:in_range=tv",
                              job.scene.ffmpeg_input);
  const nlohmann::json st = read_json(stats);
  p.note = std::to_string(st.value("keyframes", 0)) + " keys";
  remove_unless_kept(job, frames_dir);
  remove_unless_kept(job, y4m);
  return p;
}

RdPoint measure_peer(const Job& job, const Peer& peer, int crf, const fs::path& work) {
  fs::create_directories(work);
  const std::string tag = peer.name + "_crf" + std::to_string(crf);
  const fs::path stream = work / (tag + "." + peer.extension), rgb = work / (tag + ".rgb");
  RdPoint p;
  p.codec = peer.name;
  p.setting = "crf" + std::to_string(crf);
  p.encode_seconds =
      run(quote(job.tools.ffmpeg) + " -nostdin -hide_banner -loglevel error -y " + job.scene.ffmpeg_input +
          " -pix_fmt " + job.pix_fmt + " " + peer.options + " " + peer.crf_flag + " " + std::to_string(crf) +
          " -f " + peer.muxer + " " + quote(stream));
  set_rate(p, stream, job);
  decode_to_rgb24(job.tools.ffmpeg, stream, rgb);
  p.psnr = sequence_psnr(read_raw_rgb24(rgb, width(job), height(job), job.scene.reference.size()),
                         job.scene.reference);
  p.psnr_ffmpeg = ffmpeg_psnr(job.tools.ffmpeg, "-i " + quote(stream), "", job.scene.ffmpeg_input);
  remove_unless_kept(job, rgb);
  return p;
}

double format_ceiling(const Job& job, const fs::path& work) {
  fs::create_directories(work);
  const std::string ffmpeg = quote(job.tools.ffmpeg) + " -nostdin -hide_banner -loglevel error -y ";
  const std::size_t n = job.scene.reference.size();

  const fs::path as_read = work / "ffmpeg_png_read.rgb";
  run(ffmpeg + job.scene.ffmpeg_input + " -f rawvideo -pix_fmt rgb24 " + quote(as_read));
  const double same = sequence_psnr(read_raw_rgb24(as_read, width(job), height(job), n), job.scene.reference);
  remove_unless_kept(job, as_read);
  if (!std::isinf(same))
    throw std::runtime_error("ffmpeg reads " + job.scene.dir.string() +
                             "'s PNGs differently from cv::imread (PSNR " + number(same) + " dB)");

  // As the encoders get it (default conversion flags), then back as measured.
  const fs::path yuv = work / (job.pix_fmt + ".yuv"), round_trip = work / (job.pix_fmt + "_round_trip.rgb");
  run(ffmpeg + job.scene.ffmpeg_input + " -pix_fmt " + job.pix_fmt + " -f rawvideo " + quote(yuv));
  run(ffmpeg + "-f rawvideo -pix_fmt " + job.pix_fmt + " -s " + std::to_string(width(job)) + "x" +
      std::to_string(height(job)) + " -i " + quote(yuv) + " " + kMeasureSwsFlags +
      " -f rawvideo -pix_fmt rgb24 " + quote(round_trip));
  const double ceiling =
      sequence_psnr(read_raw_rgb24(round_trip, width(job), height(job), n), job.scene.reference);
  remove_unless_kept(job, yuv);
  remove_unless_kept(job, round_trip);
  return ceiling;
}

}  // namespace rd
