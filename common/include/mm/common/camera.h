// Pinhole camera in the convention of transforms.json (nerfstudio / OpenGL):
// the camera looks down its -Z axis, +Y is up, +X is right. Image coordinates
// (u, v) are continuous with (0, 0) at the top-left corner of the top-left
// pixel, so pixel (i, j) has its centre at (i + 0.5, j + 0.5). Depth is planar:
// z = -z_camera, positive in front of the camera.
#pragma once

#include <glm/glm.hpp>

namespace mm {

struct Intrinsics {
  double fx = 0, fy = 0;  // focal lengths in pixels
  double cx = 0, cy = 0;  // principal point in continuous image coordinates
};

struct Camera {
  Intrinsics k;
  glm::dmat4 cam_to_world{1.0};  // OpenGL axes, column-major as GLM stores it
};

// World-space point seen at image position (u, v) with planar depth z.
inline glm::dvec3 unproject(const Camera& cam, double u, double v, double z) {
  const glm::dvec4 p_cam((u - cam.k.cx) / cam.k.fx * z, -(v - cam.k.cy) / cam.k.fy * z, -z, 1.0);
  return glm::dvec3(cam.cam_to_world * p_cam);
}

struct Projection {
  double u = 0, v = 0;  // continuous image coordinates
  double z = 0;         // planar depth; <= 0 means behind the camera
};

// Projects a world-space point given the inverse pose (world_to_cam).
inline Projection project(const Intrinsics& k, const glm::dmat4& world_to_cam, const glm::dvec3& world) {
  const glm::dvec4 p = world_to_cam * glm::dvec4(world, 1.0);
  const double z = -p.z;
  Projection out;
  out.z = z;
  if (z > 0) {
    out.u = k.cx + k.fx * p.x / z;
    out.v = k.cy - k.fy * p.y / z;
  }
  return out;
}

// Direction (world space, not normalised) of the ray through image point (u, v).
inline glm::dvec3 ray_direction(const Camera& cam, double u, double v) {
  const glm::dvec4 d((u - cam.k.cx) / cam.k.fx, -(v - cam.k.cy) / cam.k.fy, -1.0, 0.0);
  return glm::dvec3(cam.cam_to_world * d);
}

}  // namespace mm
