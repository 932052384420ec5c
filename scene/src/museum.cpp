#include "museum.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "textures.h"

namespace mm::scene {

const Museum& museum(bool open_sky) {
  static const Museum closed = [] {
    Museum m;
    m.room = {{-4.5, 0.0, -9.0}, {4.5, 3.5, 3.0}, kFloorTiles, kCeiling, kBrickWall, kGalleryWall};
    m.boxes = {
        {{-1.4, 0.5, -3.0}, {0.3, 0.5, 0.3}, 0.3, kWoodPedestal},
        {{1.3, 0.4, -4.5}, {0.35, 0.4, 0.35}, -0.5, kMarble},
        {{2.6, 1.0, -6.5}, {0.6, 1.0, 0.05}, 0.7, kWoodPedestal},  // a leaning panel
        {{0.0, 0.95, -1.8}, {0.9, 0.008, 0.008}, 0.0, kRedRope},   // thin: the rope
    };
    m.spheres = {
        {{-1.4, 1.35, -3.0}, 0.35, kCheckerBall},
        {{0.2, 0.9, -6.5}, 0.9, kMarble},
    };
    m.cylinders = {
        {{1.3, -4.5}, 0.18, 0.8, 1.5, kBlueVase},
        {{-2.8, -6.0}, 0.35, 0.0, 3.5, kMarble},
        {{3.0, -2.0}, 0.3, 0.0, 3.5, kMarble},
        {{-0.9, -1.8}, 0.02, 0.0, 1.0, kBrass},  // rope stanchions
        {{0.9, -1.8}, 0.02, 0.0, 1.0, kBrass},
        {{2.0, -3.2}, 0.004, 1.5, 3.5, kBrass},  // thin: a hanging wire
    };
    return m;
  }();
  static const Museum open = [] {
    Museum m = closed;
    m.open_sky = true;
    return m;
  }();
  return open_sky ? open : closed;
}

glm::dvec3 sky_colour(const glm::dvec3& direction) {
  const glm::dvec3 d = glm::normalize(direction);
  const double up = std::max(0.0, d.y);
  // Bands of cloud by azimuth and elevation, so the sky has detail to track.
  const double clouds = 0.5 + 0.5 * std::sin(12.0 * std::atan2(d.x, -d.z) + 20.0 * up) * std::sin(31.0 * up);
  const glm::dvec3 base = glm::dvec3(0.55, 0.7, 0.95) * (1.0 - 0.4 * up);
  return base + (glm::dvec3(0.95, 0.95, 0.97) - base) * (0.6 * clouds * clouds);
}

bool trace(const Museum& scene, const Ray& ray, Hit& hit) {
  if (!intersect(scene.room, ray, hit)) return false;
  // Through the missing ceiling: nothing until infinity, unless an object
  // (the hanging wire, the columns) is in the way.
  if (scene.open_sky && hit.face == 1 && hit.material == kCeiling)
    hit.t = std::numeric_limits<double>::infinity();
  constexpr double t_min = 1e-9;
  for (const Box& b : scene.boxes) intersect(b, ray, t_min, hit);
  for (const Sphere& s : scene.spheres) intersect(s, ray, t_min, hit);
  for (const Cylinder& c : scene.cylinders) intersect(c, ray, t_min, hit);
  return std::isfinite(hit.t);
}

bool trace_sprite(const Museum& scene, const Ray& ray, Hit& hit) {
  constexpr double t_min = 1e-9;
  intersect(scene.boxes[0], ray, t_min, hit);
  intersect(scene.spheres[0], ray, t_min, hit);
  return std::isfinite(hit.t);
}

}  // namespace mm::scene
