// The default scene: a small gallery in the spirit of the paper's Virtual
// Museum. Objects at many depths occlude each other as the camera moves; a
// rope and a hanging wire are the thin objects (1-3 px wide at 640x360).
#pragma once

#include <vector>

#include "primitives.h"

namespace mm::scene {

struct Museum {
  RoomShell room;
  bool open_sky = false;
  std::vector<Box> boxes;
  std::vector<Sphere> spheres;
  std::vector<Cylinder> cylinders;
};

// `open_sky`: the same room without its ceiling, so the sky (at infinity)
// shows above the walls.
const Museum& museum(bool open_sky = false);

// Nearest surface along the ray; false only if the ray escapes (it cannot
// from inside the room, but callers must not rely on that).
bool trace(const Museum& scene, const Ray& ray, Hit& hit);

// The sprite: the checker ball and its pedestal alone.
bool trace_sprite(const Museum& scene, const Ray& ray, Hit& hit);

// The sky's colour in a direction: depends on the direction only, as a
// background at infinity must.
glm::dvec3 sky_colour(const glm::dvec3& direction);

}  // namespace mm::scene
