#include "mm/scene/camera_path.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <numbers>
#include <stdexcept>

namespace mm::scene {
namespace {

// Where every path starts from: standing near the entrance at eye height,
// looking into the room.
const glm::dvec3 kHomeEye(0.0, 1.6, 1.5);
const glm::dvec3 kLookAt(0.0, 1.2, -3.5);

double radians(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}

glm::dmat4 pose(const glm::dvec3& eye, double yaw_radians) {
  // Yaw about +Y; positive yaw turns the view to the left.
  glm::dmat4 m = glm::rotate(glm::dmat4(1.0), yaw_radians, glm::dvec3(0, 1, 0));
  m[3] = glm::dvec4(eye, 1.0);
  return m;
}

glm::dmat4 look_at_pose(const glm::dvec3& eye, const glm::dvec3& target) {
  // glm::lookAt builds world-to-camera in OpenGL axes; we store its inverse.
  return glm::inverse(glm::lookAt(eye, target, glm::dvec3(0, 1, 0)));
}

}  // namespace

std::optional<PathKind> parse_path_kind(const std::string& name) {
  if (name == "slide") return PathKind::slide;
  if (name == "orbit") return PathKind::orbit;
  if (name == "dolly") return PathKind::dolly;
  if (name == "pan") return PathKind::pan;
  if (name == "walk") return PathKind::walk;
  if (name == "static") return PathKind::still;
  if (name == "grid") return PathKind::grid;
  return std::nullopt;
}

const char* path_kind_name(PathKind kind) {
  switch (kind) {
    case PathKind::slide: return "slide";
    case PathKind::orbit: return "orbit";
    case PathKind::dolly: return "dolly";
    case PathKind::pan: return "pan";
    case PathKind::walk: return "walk";
    case PathKind::still: return "static";
    case PathKind::grid: return "grid";
  }
  return "?";
}

Intrinsics default_intrinsics(int width, int height) {
  Intrinsics k;
  k.fx = 0.5 * width / std::tan(radians(kHorizontalFovDegrees) / 2);
  k.fy = k.fx;  // square pixels
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  return k;
}

std::vector<PathFrame> make_camera_path(PathKind kind, int frames, LatticeSize lattice) {
  if (frames < 1) throw std::invalid_argument("a camera path needs at least one frame");
  if (kind == PathKind::grid && lattice.cols * lattice.rows != frames)
    throw std::invalid_argument("grid: frames must equal cols * rows");
  std::vector<PathFrame> out(static_cast<size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    // s runs over [0, 1] along the path.
    const double s = frames > 1 ? double(i) / (frames - 1) : 0.0;
    PathFrame& f = out[size_t(i)];
    switch (kind) {
      case PathKind::slide:  // 2 m sideways, parallel to the image plane
        f.cam_to_world = pose(kHomeEye + glm::dvec3(-1.0 + 2.0 * s, 0, 0), 0.0);
        break;
      case PathKind::orbit: {  // 40 degrees around the room's centre piece
        const double a = radians(-20.0 + 40.0 * s);
        const glm::dvec3 arm = kHomeEye - kLookAt;
        const double r = std::hypot(arm.x, arm.z);
        const glm::dvec3 eye(kLookAt.x + r * std::sin(a), kHomeEye.y, kLookAt.z + r * std::cos(a));
        f.cam_to_world = look_at_pose(eye, kLookAt);
        break;
      }
      case PathKind::dolly:  // 2 m straight ahead
        f.cam_to_world = pose(kHomeEye + glm::dvec3(0, 0, -2.0 * s), 0.0);
        break;
      case PathKind::pan:  // turn from 25 degrees right to 25 degrees left
        f.cam_to_world = pose(kHomeEye, radians(-25.0 + 50.0 * s));
        break;
      case PathKind::walk: {  // a curved stroll: forward and sideways while turning, eyes bobbing
        const double a = radians(30.0 * s);
        const glm::dvec3 eye =
            kHomeEye + glm::dvec3(-1.6 * (1 - std::cos(a)), 0.03 * std::sin(6 * std::numbers::pi * s), -2.0 * s);
        // A little pitch that changes along the way, so no axis stays fixed.
        const double pitch = radians(-4.0 * std::sin(std::numbers::pi * s));
        f.cam_to_world = pose(eye, a) * glm::rotate(glm::dmat4(1.0), pitch, glm::dvec3(1, 0, 0));
        break;
      }
      case PathKind::still: f.cam_to_world = pose(kHomeEye, 0.0); break;
      case PathKind::grid: {  // a 1 m x 0.6 m window of viewpoints
        const int c = i % lattice.cols, r = i / lattice.cols;
        const double sx = lattice.cols > 1 ? double(c) / (lattice.cols - 1) : 0.5;
        const double sy = lattice.rows > 1 ? double(r) / (lattice.rows - 1) : 0.5;
        f.cam_to_world = pose(kHomeEye + glm::dvec3(-0.5 + sx, 0.3 - 0.6 * sy, 0), 0.0);
        f.lattice_col = c;
        f.lattice_row = r;
        break;
      }
    }
  }
  return out;
}

}  // namespace mm::scene
