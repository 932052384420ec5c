// mm_rd_bench's material and measurements: one mmscene render per camera
// path, or a sequence rendered elsewhere (--scene-dir, e.g. Blender), whose
// PNGs are the reference for every codec; the codecs and how one RD point of
// each is made, and what is measured per path.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "bd_rate.h"
#include "bench_common.h"

namespace mm::bench {

struct Scene {
  std::string path;  // mmscene --path, or the --scene-dir directory's basename
  // --scene-dir: the directory given, whose render is used as it is (size and
  // frames from its files); empty for an mmscene render.
  std::string source;
  int width = 640, height = 360, frames = 96;
  int supersample = 1;  // mmscene --supersample: K x K samples per pixel (mmscene renders only)
  double fps = 30;
  std::string dir, transforms;  // the render's directory, the transforms.json the codecs read
  // "-framerate F -start_number S -i 'DIR/images/frame_%05d.png'": ffmpeg's
  // image2 reader over exactly the files of transforms.json, in its order.
  std::string ffmpeg_input;
  std::vector<RgbImage> reference;  // the PNGs
};

// Renders the scene with `mmscene` into scene.dir (or, with `reuse`, keeps a
// matching render there) and loads it. Throws on any failure.
void prepare_scene(const std::string& mmscene, Scene& scene, bool reuse);
// Loads the sequence in scene.source (the layout mmenc reads, docs/input.md):
// the frames of its transforms.json whose colour and depth files exist, up to
// the first missing one. When some are missing, a transforms.json of those
// frames alone (absolute paths) is written to `work` (created) for the codecs.
// Size and frame count come from the files. Throws on any failure.
void prepare_scene_dir(Scene& scene, const std::string& work);

struct Tools {
  std::string mmscene, mmenc, mmdec, ffmpeg;
};

// What every measurement of one path shares.
struct Job {
  const Scene& scene;
  const Tools& tools;
  std::string pix_fmt;  // the peers' pixel format: yuv420p, yuv444p or gbrp (RGB, see all_peers)
  bool keep = false;    // keep decoded frames (otherwise deleted once measured)
};

struct RdPoint {
  std::string codec;            // "ours", "x265", "x264", "aom"
  std::string setting;          // e.g. "q50 t30" or "crf28"
  std::uint64_t bytes = 0;      // the whole stream file: .mmv, or the raw .265/.264/.ivf
  double kbps = kNa;            // bits / frames * fps / 1000
  double bpp = kNa;             // bits / (frames * width * height)
  double psnr = kNa;            // sequence_psnr against the original PNGs, dB
  double psnr_ffmpeg = kNa;     // ffmpeg's psnr filter (second opinion), dB
  double psnr_mmdec = kNa;      // ours only: mmdec --psnr's own figure, dB
  double encode_seconds = kNa;  // wall time of the encoder command
  std::string note;             // e.g. "4 keys" for ours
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
  std::string name, options;  // "x265", encoder options without the quality value
  std::vector<int> crfs;
  std::string muxer, extension;  // a raw bitstream: hevc/.265, h264/.264, ivf/.ivf
  std::string pix_fmt;           // what ffmpeg hands the encoder (-pix_fmt)
};
// The peers fed `pix_fmt`. For yuv420p and yuv444p every peer gets it. For
// gbrp the peers code RGB as it is (no YCbCr matrix, no chroma subsampling):
// x265 and libaom get gbrp (GBR 4:4:4, identity matrix), x264 is libx264rgb
// fed rgb24 (which it codes as GBR 4:4:4 too).
std::vector<Peer> all_peers(const std::string& pix_fmt);

// Encode and measure one point in `work` (created). Throw on any failure.
RdPoint measure_ours(const Job& job, const OursSetting& setting, const std::string& work);
RdPoint measure_peer(const Job& job, const Peer& peer, int crf, const std::string& work);
// The PSNR of the peers' pixel format alone (PNG -> pix_fmt -> rgb24, nothing
// encoded), after checking that ffmpeg reads the PNGs exactly as cv::imread
// does (otherwise the comparison would be unfair; throws).
double format_ceiling(const Job& job, const std::string& work);

struct PathResult {
  Scene scene;  // without its frames
  std::string pix_fmt;
  double format_ceiling_psnr = kNa;  // the ceiling no peer can exceed in this measure
  std::vector<RdPoint> points;
  std::vector<std::pair<std::string, BdRate>> bd;  // peer -> BD-rate of ours against it
  std::vector<RatePoint> curve(const std::string& codec) const;
};

void print_path_table(const PathResult& result);
void print_bd_table(const std::vector<PathResult>& results, const std::vector<std::string>& peers);
// One row per RD point (record "point"), format ceiling ("ceiling") and
// BD-rate ("bdrate"), all with the same columns; unused fields are empty.
void write_rd_csv(const std::string& file, const std::vector<PathResult>& results);

}  // namespace mm::bench
