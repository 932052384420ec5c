// The default scene: a small gallery in the spirit of the paper's Virtual
// Museum. Objects at many depths occlude each other as the camera moves; a
// rope and a hanging wire are the thin objects (1-3 px wide at 640x360).
#pragma once

#include <vector>

#include "primitives.h"

namespace mm::scene {

struct Museum {
  RoomShell room;
  std::vector<Box> boxes;
  std::vector<Sphere> spheres;
  std::vector<Cylinder> cylinders;
};

const Museum& museum();

// Nearest surface along the ray; false only if the ray escapes (it cannot
// from inside the room, but callers must not rely on that).
bool trace(const Museum& scene, const Ray& ray, Hit& hit);

}  // namespace mm::scene
