#include "museum.h"

#include "textures.h"

namespace mm::scene {

const Museum& museum() {
  static const Museum scene = [] {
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
  return scene;
}

bool trace(const Museum& scene, const Ray& ray, Hit& hit) {
  if (!intersect(scene.room, ray, hit)) return false;
  constexpr double t_min = 1e-9;
  for (const Box& b : scene.boxes) intersect(b, ray, t_min, hit);
  for (const Sphere& s : scene.spheres) intersect(s, ray, t_min, hit);
  for (const Cylinder& c : scene.cylinders) intersect(c, ray, t_min, hit);
  return true;
}

}  // namespace mm::scene
