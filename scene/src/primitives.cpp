#include "primitives.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace mm::scene {

bool intersect(const RoomShell& room, const Ray& ray, Hit& hit) {
  // From inside, the first wall reached is the nearest exit over the axes.
  double best = std::numeric_limits<double>::infinity();
  int axis = -1;
  bool positive = false;
  for (int a = 0; a < 3; ++a) {
    if (ray.dir[a] == 0) continue;
    const bool pos = ray.dir[a] > 0;
    const double t = ((pos ? room.hi[a] : room.lo[a]) - ray.origin[a]) / ray.dir[a];
    if (t > 0 && t < best) {
      best = t;
      axis = a;
      positive = pos;
    }
  }
  if (axis < 0) return false;
  const glm::dvec3 p = ray.origin + best * ray.dir;
  hit.t = best;
  hit.sphere = false;
  hit.normal = glm::dvec3(0);
  hit.normal[axis] = positive ? -1.0 : 1.0;
  if (axis == 1) {
    hit.surface = {p.x, p.z};
    hit.material = positive ? room.ceiling_material : room.floor_material;
    hit.face = positive ? 1 : 0;
  } else if (axis == 0) {
    hit.surface = {p.z, p.y};
    hit.material = room.wall_material;
    hit.face = positive ? 3 : 2;
  } else {
    hit.surface = {p.x, p.y};
    hit.material = positive ? room.wall_material : room.back_wall_material;
    hit.face = positive ? 5 : 4;
  }
  return true;
}

bool intersect(const Box& box, const Ray& ray, double t_min, Hit& hit) {
  // Slab test in the box's own frame.
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const glm::dvec3 o = ray.origin - box.center;
  const glm::dvec3 lo(c * o.x - s * o.z, o.y, s * o.x + c * o.z);
  const glm::dvec3 ld(c * ray.dir.x - s * ray.dir.z, ray.dir.y, s * ray.dir.x + c * ray.dir.z);
  double t0 = -std::numeric_limits<double>::infinity();
  double t1 = std::numeric_limits<double>::infinity();
  int enter_axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (ld[a] == 0) {
      if (std::abs(lo[a]) > box.half[a]) return false;
      continue;
    }
    double ta = (-box.half[a] - lo[a]) / ld[a];
    double tb = (box.half[a] - lo[a]) / ld[a];
    if (ta > tb) std::swap(ta, tb);
    if (ta > t0) {
      t0 = ta;
      enter_axis = a;
    }
    t1 = std::min(t1, tb);
  }
  if (enter_axis < 0 || t0 > t1 || t0 <= t_min || t0 >= hit.t) return false;
  const glm::dvec3 lp = lo + t0 * ld;
  glm::dvec3 ln(0);
  ln[enter_axis] = ld[enter_axis] > 0 ? -1.0 : 1.0;
  hit.t = t0;
  hit.sphere = false;
  // Back to world: the inverse of the rotation above.
  hit.normal = glm::dvec3(c * ln.x + s * ln.z, ln.y, -s * ln.x + c * ln.z);
  const int u_axis = enter_axis == 0 ? 2 : 0;
  const int v_axis = enter_axis == 1 ? 2 : 1;
  hit.surface = {lp[u_axis] + box.half[u_axis], lp[v_axis] + box.half[v_axis]};
  hit.face = enter_axis * 2 + (ln[enter_axis] > 0 ? 1 : 0);
  hit.material = box.material;
  return true;
}

bool intersect(const Sphere& sphere, const Ray& ray, double t_min, Hit& hit) {
  const glm::dvec3 oc = ray.origin - sphere.center;
  const double a = glm::dot(ray.dir, ray.dir);
  const double b = glm::dot(oc, ray.dir);
  const double cc = glm::dot(oc, oc) - sphere.radius * sphere.radius;
  const double disc = b * b - a * cc;
  if (disc < 0) return false;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t <= t_min || t >= hit.t) return false;
  const glm::dvec3 n = (ray.origin + t * ray.dir - sphere.center) / sphere.radius;
  hit.t = t;
  hit.normal = n;
  // Longitude and latitude, in metres along the surface.
  hit.surface = {std::atan2(n.x, n.z) * sphere.radius, std::asin(std::clamp(n.y, -1.0, 1.0)) * sphere.radius};
  hit.face = 0;
  hit.material = sphere.material;
  hit.sphere = true;
  return true;
}

bool intersect(const Cylinder& cyl, const Ray& ray, double t_min, Hit& hit) {
  bool found = false;
  // Side: solve in the horizontal plane.
  const double ox = ray.origin.x - cyl.center_xz.x, oz = ray.origin.z - cyl.center_xz.y;
  const double a = ray.dir.x * ray.dir.x + ray.dir.z * ray.dir.z;
  if (a > 0) {
    const double b = ox * ray.dir.x + oz * ray.dir.z;
    const double cc = ox * ox + oz * oz - cyl.radius * cyl.radius;
    const double disc = b * b - a * cc;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double y = ray.origin.y + t * ray.dir.y;
      if (t > t_min && t < hit.t && y >= cyl.y0 && y <= cyl.y1) {
        const double nx = (ox + t * ray.dir.x) / cyl.radius, nz = (oz + t * ray.dir.z) / cyl.radius;
        hit.t = t;
        hit.normal = glm::dvec3(nx, 0, nz);
        hit.surface = {std::atan2(nx, nz) * cyl.radius, y};
        hit.face = 0;
        hit.material = cyl.material;
        hit.sphere = false;
        found = true;
      }
    }
  }
  // Caps.
  if (ray.dir.y != 0) {
    for (int cap = 0; cap < 2; ++cap) {
      const double y = cap ? cyl.y1 : cyl.y0;
      const double t = (y - ray.origin.y) / ray.dir.y;
      if (t <= t_min || t >= hit.t) continue;
      const double px = ox + t * ray.dir.x, pz = oz + t * ray.dir.z;
      if (px * px + pz * pz > cyl.radius * cyl.radius) continue;
      hit.t = t;
      hit.normal = glm::dvec3(0, ray.dir.y > 0 ? -1.0 : 1.0, 0);
      hit.surface = {px, pz};
      hit.face = 1 + cap;
      hit.material = cyl.material;
      hit.sphere = false;
      found = true;
    }
  }
  return found;
}

}  // namespace mm::scene
