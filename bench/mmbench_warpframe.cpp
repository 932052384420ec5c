#include "mmbench_warpframe.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/photo.hpp>
#include <opencv2/rgbd/depth.hpp>

#include "mmbench_timing.h"

namespace mm::bench {
namespace {

// OpenCV's camera matrix for our intrinsics: OpenCV puts pixel (i, j)'s
// centre at (i, j), ours at (i + 0.5, j + 0.5).
cv::Mat camera_matrix(const Intrinsics& k) {
  return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx - 0.5, 0, k.fy, k.cy - 0.5, 0, 0, 1);
}

// Rt taking points from the source camera's OpenCV frame (x right, y down,
// z forward) to the target's: ours are OpenGL axes (y up, looking down -z),
// so both ends flip y and z.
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

// One in-between from both keyframes; `out` is RGB like the sources.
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
    const cv::Vec3b* ia = image[0].ptr<cv::Vec3b>(y);
    const cv::Vec3b* ib = image[1].ptr<cv::Vec3b>(y);
    const float* da = depth[0].ptr<float>(y);
    const float* db = depth[1].ptr<float>(y);
    const std::uint8_t* ma = mask[0].ptr<std::uint8_t>(y);
    const std::uint8_t* mb = mask[1].ptr<std::uint8_t>(y);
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

}  // namespace

Measurement measure_warpframe(const testing::MuseumArc& arc, const std::string& path, int reps,
                              double floor_ms) {
  const int spacing = int(arc.frames.size()) - 1;
  const Keyframe a = keyframe(arc.frames.front(), arc.cameras.front());
  const Keyframe b = keyframe(arc.frames.back(), arc.cameras.back());
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  Measurement m;
  m.method = "opencv-warpframe";
  m.path = path;
  m.width = a.image.cols;
  m.height = a.image.rows;
  m.threads = 1;
  m.floor_ms = floor_ms;
  cv::Mat out;
  const auto t0 = Clock::now();
  for (int k = 1; k < spacing; ++k) {
    render(a, b, arc.cameras[std::size_t(k)], out);
    m.error.add(to_image(out), arc.frames[std::size_t(k)].color);
  }
  const Timing timing = median_timing(reps_within(ms_since(t0), reps), [&] {
    for (int k = 1; k < spacing; ++k) render(a, b, arc.cameras[std::size_t(k)], out);
  });
  m.decode_ms = timing.wall_ms / double(spacing - 1);
  m.cpu_ms = timing.cpu_ms / double(spacing - 1);
  cv::setNumThreads(threads);
  return m;
}

}  // namespace mm::bench
