#include "mm/analysis/reference.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mm/analysis/splat.h"
#include "mm/bitstream/fixed_point.h"
#include "mm/core/block_mover.h"
#include "mm/core/canvas.h"
#include "mm/core/hole_fill.h"
#include "mm/encoder/correspondence.h"
#include "mm/encoder/priority.h"

namespace mm::analysis {

using enc::common_frame;
using enc::PixelTracks;
using enc::PriorityFrame;
using enc::SourceView;
using enc::track_pixels;

namespace {

std::uint16_t label_of(double depth, double nearest) {
  if (std::isinf(depth)) return 0;
  if (depth <= 0) return 65535;
  return std::uint16_t(std::lround(std::clamp(nearest / depth, 0.0, 1.0) * 65535.0));
}

ReferenceResult finish(core::Canvas& canvas, std::uint32_t t) {
  const core::FrameParams params = core::arc_params(t);
  const std::uint32_t weights[core::kMaxSources] = {params.sources[0].weight, params.sources[1].weight, 0};
  ReferenceResult r;
  r.uncovered = canvas.resolve(weights, r.image);
  r.coverage_before_fill = canvas.coverage();
  core::fill_holes(r.image, canvas.coverage(), canvas.labels());
  return r;
}

}  // namespace

ReferenceResult exact_reprojection(const SourceView& a, const SourceView& b, const Camera& target,
                                   std::uint32_t t, bool use_b) {
  const glm::dmat4 to_target = glm::inverse(target.cam_to_world);
  const int w = a.color->width, h = a.color->height;
  core::Canvas canvas;
  canvas.reset(w, h, 2);
  // Labels relative to a fixed near depth keep both sources comparable.
  constexpr double kNear = 0.01;
  for (int src = 0; src < (use_b ? 2 : 1); ++src) {
    const SourceView& s = src == 0 ? a : b;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const double z = s.depth->at(x, y);
        const glm::dvec4 world = std::isfinite(z)
                                     ? glm::dvec4(unproject(s.camera, x + 0.5, y + 0.5, z), 1.0)
                                     : glm::dvec4(ray_direction(s.camera, x + 0.5, y + 0.5), 0.0);
        const glm::dvec4 p = to_target * world;
        const double zt = -p.z;
        if (!(zt > 1e-9)) continue;
        const double u = target.k.cx + target.k.fx * p.x / zt, v = target.k.cy - target.k.fy * p.y / zt;
        if (!(u >= 0 && v >= 0 && u < w && v < h)) continue;
        const double depth = world.w == 0 ? std::numeric_limits<double>::infinity() : zt;
        splat_nearest(canvas, src, int(u), int(v), s.color->at(x, y), label_of(depth, kNear));
      }
    }
  }
  return finish(canvas, t);
}

void morph_maps(const SourceView& a, const SourceView& b, MorphMap& a_to_b, MorphMap& b_to_a) {
  const PriorityFrame common = common_frame(a.camera, b.camera);
  constexpr double kNear = 0.01;
  for (int src = 0; src < 2; ++src) {
    const SourceView& from = src == 0 ? a : b;
    const Camera& to = src == 0 ? b.camera : a.camera;
    MorphMap& m = src == 0 ? a_to_b : b_to_a;
    const PixelTracks tracks = track_pixels(from, std::span<const Camera>(&to, 1));
    m.width = tracks.width;
    m.height = tracks.height;
    m.offset = tracks.displacement;
    m.label.resize(tracks.world.size());
    for (std::size_t i = 0; i < tracks.world.size(); ++i) {
      m.label[i] = label_of(common.depth(tracks.world[i]), kNear);
      // An untrackable pixel is parked far outside so it is never drawn.
      if (!tracks.valid[i]) m.offset[i] = glm::vec2(1e9f);
    }
  }
}

ReferenceResult zbuffer_warp(const RgbImage& a, const MorphMap& a_to_b, const RgbImage& b,
                             const MorphMap& b_to_a, std::uint32_t t) {
  const int w = a.width, h = a.height;
  core::Canvas canvas;
  canvas.reset(w, h, 2);
  const float ft = float(t) / float(bs::kTOne);
  for (int src = 0; src < 2; ++src) {
    const RgbImage& img = src == 0 ? a : b;
    const MorphMap& m = src == 0 ? a_to_b : b_to_a;
    const float s = src == 0 ? ft : 1.0f - ft;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
        const float u = float(x) + 0.5f + s * m.offset[i].x, v = float(y) + 0.5f + s * m.offset[i].y;
        if (!(u >= 0 && v >= 0 && u < float(w) && v < float(h))) continue;
        splat_nearest(canvas, src, int(u), int(v), img.at(x, y), m.label[i]);
      }
    }
  }
  return finish(canvas, t);
}

}  // namespace mm::analysis
