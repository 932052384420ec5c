// Ray intersection with the few shapes the museum is built from. Every shape
// reports its surface coordinates in metres so textures have a fixed world
// scale and stay put as the camera moves.
#pragma once

#include <glm/glm.hpp>

namespace mm::scene {

struct Ray {
  glm::dvec3 origin;
  glm::dvec3 dir;  // not necessarily unit length; hits are in units of dir
};

struct Hit {
  double t = 0;
  glm::dvec3 normal{0};   // unit, facing the ray
  glm::dvec2 surface{0};  // texture coordinates in metres
  int face = 0;           // which face of a box / part of a shape
  int material = 0;
  bool sphere = false;    // the shape hit is a sphere (glossy when asked)
};

// The inside of an axis-aligned box: the room. The viewer is always inside.
struct RoomShell {
  glm::dvec3 lo, hi;
  int floor_material, ceiling_material, wall_material, back_wall_material;
};

// A box turned by `yaw` radians about the vertical axis through `center`.
struct Box {
  glm::dvec3 center;
  glm::dvec3 half;
  double yaw = 0;
  int material = 0;
};

struct Sphere {
  glm::dvec3 center;
  double radius = 0;
  int material = 0;
};

// Vertical cylinder with flat caps, from y0 to y1.
struct Cylinder {
  glm::dvec2 center_xz;
  double radius = 0;
  double y0 = 0, y1 = 0;
  int material = 0;
};

// Each returns true and fills `hit` if the shape is hit at t in (t_min, hit.t).
bool intersect(const RoomShell& room, const Ray& ray, Hit& hit);
bool intersect(const Box& box, const Ray& ray, double t_min, Hit& hit);
bool intersect(const Sphere& sphere, const Ray& ray, double t_min, Hit& hit);
bool intersect(const Cylinder& cyl, const Ray& ray, double t_min, Hit& hit);

}  // namespace mm::scene
