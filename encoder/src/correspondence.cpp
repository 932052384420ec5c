#include "mm/encoder/correspondence.h"

#include <cmath>

namespace mm::enc {

PixelTracks track_pixels(const SourceView& source, std::span<const Camera> targets) {
  const DepthImage& depth = *source.depth;
  PixelTracks t;
  t.width = depth.width;
  t.height = depth.height;
  t.targets = int(targets.size());
  const std::size_t n = std::size_t(t.width) * std::size_t(t.height);
  t.displacement.resize(n * targets.size());
  t.valid.assign(n, 1);
  t.world.resize(n);
  t.disparity.resize(n);

  std::vector<glm::dmat4> to_target;
  for (const Camera& c : targets) to_target.push_back(glm::inverse(c.cam_to_world));

  const Camera& cam = source.camera;
  for (int y = 0; y < t.height; ++y) {
    for (int x = 0; x < t.width; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(t.width) + std::size_t(x);
      const double u = x + 0.5, v = y + 0.5, z = depth.at(x, y);
      if (is_transparent(depth.at(x, y))) t.valid[i] = 0;  // not part of the object: never in a block
      // Sky is a direction: w = 0, so only rotation moves it.
      const glm::dvec4 world = std::isfinite(z) ? glm::dvec4(unproject(cam, u, v, z), 1.0)
                                                : glm::dvec4(ray_direction(cam, u, v), 0.0);
      t.world[i] = world;
      t.disparity[i] = std::isfinite(z) && z > 0 ? float(1.0 / z) : 0.0f;
      for (std::size_t k = 0; k < targets.size(); ++k) {
        const glm::dvec4 p = to_target[k] * world;
        const double zt = -p.z;
        glm::vec2& d = t.displacement[k * n + i];
        if (!(zt > 1e-9)) {
          t.valid[i] = 0;
          d = glm::vec2(0);
          continue;
        }
        const Intrinsics& kt = targets[k].k;
        d = glm::vec2(float(kt.cx + kt.fx * p.x / zt - u), float(kt.cy - kt.fy * p.y / zt - v));
      }
    }
  }
  return t;
}

}  // namespace mm::enc
