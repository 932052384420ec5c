// mmbench's peers, on the same frames as the codec: the per-pixel Z-buffer
// warp, OpenCV contrib's depth-image-based rendering and ffmpeg minterpolate.
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/photo.hpp>
#include <opencv2/rgbd/depth.hpp>
#include <stdexcept>

#include "mm/analysis/reference.h"
#include "mmbench.h"

namespace mm::bench {
namespace {

// OpenCV's camera matrix for our intrinsics: OpenCV puts pixel (i, j)'s
// centre at (i, j), ours at (i + 0.5, j + 0.5).
cv::Mat camera_matrix(const Intrinsics& k) {
  return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx - 0.5, 0, k.fy, k.cy - 0.5, 0, 0, 1);
}

// Rt from the source camera's OpenCV frame (x right, y down, z forward) to
// the target's: ours are OpenGL axes (y up, looking down -z), so both ends
// flip y and z.
cv::Mat relative_pose(const Camera& source, const Camera& target) {
  const glm::dmat4 flip(1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1);
  const glm::dmat4 m = flip * glm::inverse(target.cam_to_world) * source.cam_to_world * flip;
  cv::Mat rt(4, 4, CV_64F);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) rt.at<double>(r, c) = m[c][r];  // GLM is column-major
  return rt;
}

struct Keyframe {
  cv::Mat image, depth, mask;  // mask: finite depth (sky is not warped)
  Camera camera;
};

Keyframe keyframe(const scene::RenderedFrame& f, const Camera& camera) {
  Keyframe k;
  k.image = cv::Mat(f.color.height, f.color.width, CV_8UC3, const_cast<std::uint8_t*>(f.color.pixels.data()));
  k.depth = cv::Mat(f.depth.height, f.depth.width, CV_32F, const_cast<float*>(f.depth.values.data()));
  k.mask = cv::Mat(k.depth.size(), CV_8U);
  for (int y = 0; y < k.depth.rows; ++y)
    for (int x = 0; x < k.depth.cols; ++x)
      k.mask.at<std::uint8_t>(y, x) = std::isfinite(k.depth.at<float>(y, x)) ? 255 : 0;
  k.camera = camera;
  return k;
}

// Each keyframe forward-warped to the target camera (per pixel, its own
// Z-buffer, nearest pixel), the nearer depth wins, and the pixels neither
// reached filled by cv::inpaint (Telea, radius 3). `out` is RGB.
void render(const Keyframe& a, const Keyframe& b, const Camera& target, cv::Mat& out) {
  const cv::Mat k = camera_matrix(target.k);
  cv::Mat image[2], depth[2], mask[2];
  const Keyframe* src[2] = {&a, &b};
  for (int s = 0; s < 2; ++s)
    cv::rgbd::warpFrame(src[s]->image, src[s]->depth, src[s]->mask, relative_pose(src[s]->camera, target), k,
                        cv::Mat(), image[s], depth[s], mask[s]);
  // warpFrame leaves unreached pixels of its image unset: the masks say
  // which were written.
  cv::Mat merged(image[0].size(), CV_8UC3), holes(image[0].size(), CV_8U);
  for (int y = 0; y < merged.rows; ++y) {
    const cv::Vec3b *ia = image[0].ptr<cv::Vec3b>(y), *ib = image[1].ptr<cv::Vec3b>(y);
    const float *da = depth[0].ptr<float>(y), *db = depth[1].ptr<float>(y);
    const std::uint8_t *ma = mask[0].ptr<std::uint8_t>(y), *mb = mask[1].ptr<std::uint8_t>(y);
    cv::Vec3b* o = merged.ptr<cv::Vec3b>(y);
    std::uint8_t* h = holes.ptr<std::uint8_t>(y);
    for (int x = 0; x < merged.cols; ++x) {
      const bool use_b = mb[x] && (!ma[x] || db[x] < da[x]);
      o[x] = use_b ? ib[x] : ma[x] ? ia[x] : cv::Vec3b(0, 0, 0);
      h[x] = ma[x] || mb[x] ? 0 : 255;
    }
  }
  cv::inpaint(merged, holes, out, 3, cv::INPAINT_TELEA);
}

RgbImage to_image(const cv::Mat& m) {
  RgbImage img(m.cols, m.rows);
  for (int y = 0; y < m.rows; ++y) std::copy_n(m.ptr<std::uint8_t>(y), std::size_t(m.cols) * 3, img.at(0, y));
  return img;
}

// The keyframes go in as a 1 fps clip and the filter runs at fps=spacing, so
// output frame k is the view at t = k / spacing. Scene-cut detection is off:
// with it, a large camera move counts as a cut and the filter only repeats
// frames. The filter works in YUV: yuv444p and back (no chroma subsampling).
std::string minterpolate(const std::string& input, const RgbImage& a, int spacing, const char* mode) {
  return "ffmpeg -hide_banner -v error -nostdin -f rawvideo -pix_fmt rgb24 -s " + std::to_string(a.width) +
         "x" + std::to_string(a.height) + " -r 1 -i " + quote(input) +
         " -vf format=yuv444p,minterpolate=fps=" + std::to_string(spacing) + ":mi_mode=" + mode +
         ":scd=none,format=rgb24 -f rawvideo -pix_fmt rgb24 -";
}

// Median wall and CPU time of the command; `out` gets the last run's frames.
Timing timed_run(const std::string& cmd, int reps, const RgbImage& a, std::vector<RgbImage>& out) {
  std::string bytes;
  const Timing timing = median_timing(
      reps, [&] { bytes = capture(cmd); }, true);
  out = split_raw(bytes, a.width, a.height);
  return timing;
}

}  // namespace

Measurement measurement(const char* method, const std::string& path, const RgbImage& frame, int threads) {
  Measurement m;
  m.method = method;
  m.path = path;
  m.width = frame.width;
  m.height = frame.height;
  m.threads = threads;
  return m;
}

// The paper's basic method: per-pixel morph maps drawn with a Z-buffer,
// blended and hole-filled as the decoder does; the maps are made once per arc
// and not timed, as the encoder would. `t` is the codec's, so both blend alike.
Measurement measure_zbuffer(const testing::MuseumArc& arc, const std::string& path,
                            const std::vector<std::uint32_t>& t, int reps) {
  analysis::MorphMap ab, ba;
  analysis::morph_maps(arc.a(), arc.b(), ab, ba);
  const RgbImage& a = arc.frames.front().color;
  const RgbImage& b = arc.frames.back().color;
  Measurement m = measurement("zbuffer", path, a, 1);
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < t.size(); ++k)
    m.error.add(analysis::psnr(analysis::zbuffer_warp(a, ab, b, ba, t[k]).image, arc.frames[k + 1].color));
  const Timing timing = median_timing(reps_within(ms_since(t0), reps), [&] {
    for (std::uint32_t tk : t) analysis::zbuffer_warp(a, ab, b, ba, tk);
  });
  m.decode_ms = timing.wall_ms / double(t.size());
  m.cpu_ms = timing.cpu_ms / double(t.size());
  return m;
}

// One OpenCV thread, like the codec's one-thread rows.
Measurement measure_warpframe(const testing::MuseumArc& arc, const std::string& path, int reps) {
  const int spacing = int(arc.frames.size()) - 1;
  const Keyframe a = keyframe(arc.frames.front(), arc.cameras.front());
  const Keyframe b = keyframe(arc.frames.back(), arc.cameras.back());
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  Measurement m = measurement("opencv-warpframe", path, arc.frames[0].color, 1);
  cv::Mat out;
  const auto t0 = Clock::now();
  for (int k = 1; k < spacing; ++k) {
    render(a, b, arc.cameras[std::size_t(k)], out);
    m.error.add(analysis::psnr(to_image(out), arc.frames[std::size_t(k)].color));
  }
  const Timing timing = median_timing(reps_within(ms_since(t0), reps), [&] {
    for (int k = 1; k < spacing; ++k) render(a, b, arc.cameras[std::size_t(k)], out);
  });
  m.decode_ms = timing.wall_ms / double(spacing - 1);
  m.cpu_ms = timing.cpu_ms / double(spacing - 1);
  cv::setNumThreads(threads);
  return m;
}

// ffmpeg's motion-compensated interpolation (mi_mode=mci) given the two
// keyframes alone; the filter holds one frame back before it emits an
// interval, so keyframe B is sent twice. decode_ms and cpu_ms are the ffmpeg
// process's; net_ms is less the identical pipeline with mi_mode=dup (process
// start, reading, conversions and output alone).
Measurement measure_minterpolate(const testing::MuseumArc& arc, const std::string& path,
                                 const std::string& dir, int reps) {
  const RgbImage& a = arc.frames.front().color;
  const RgbImage& b = arc.frames.back().color;
  const int spacing = int(arc.frames.size()) - 1;
  const std::string input = dir + "/minterpolate_in.rgb";
  write_raw(input, {&a, &b, &b});
  std::vector<RgbImage> frames, unused;
  const Timing mci = timed_run(minterpolate(input, a, spacing, "mci"), reps, a, frames);
  const Timing dup = timed_run(minterpolate(input, a, spacing, "dup"), reps, a, unused);
  if (int(frames.size()) < spacing)
    throw std::runtime_error("minterpolate made " + std::to_string(frames.size()) + " frames, expected " +
                             std::to_string(spacing + 1));
  // Output frame 0 is keyframe A through the YUV round trip: if it is not
  // close, the frames are not where this code takes them from.
  if (const double first = analysis::psnr(frames[0], a).rgb; first < 40)
    std::printf("WARNING: %s %dx%d: minterpolate's frame 0 is %.1f dB from keyframe A (frames misplaced?)\n",
                path.c_str(), a.width, a.height, first);
  Measurement m = measurement("minterpolate", path, a, 0);
  for (int k = 1; k < spacing; ++k)
    m.error.add(analysis::psnr(frames[std::size_t(k)], arc.frames[std::size_t(k)].color));
  m.decode_ms = mci.wall_ms / double(spacing - 1);
  m.cpu_ms = mci.cpu_ms / double(spacing - 1);
  m.net_ms = (mci.wall_ms - dup.wall_ms) / double(spacing - 1);
  return m;
}

}  // namespace mm::bench
