// The camera convention of common/include/mm/camera.h against values worked
// out by hand from its definition (OpenGL axes, pixel centres at +0.5).
#include "mm/common/camera.h"

#include <gtest/gtest.h>

namespace {

mm::Camera test_camera() {
  mm::Camera cam;
  cam.k = {100.0, 100.0, 32.0, 24.0};  // a 64x48 image
  return cam;
}

TEST(Camera, PointOnTheOpticalAxisProjectsToThePrincipalPoint) {
  const mm::Camera cam = test_camera();
  const mm::Projection p = mm::project(cam.k, glm::inverse(cam.cam_to_world), {0, 0, -5});
  EXPECT_DOUBLE_EQ(p.u, 32.0);
  EXPECT_DOUBLE_EQ(p.v, 24.0);
  EXPECT_DOUBLE_EQ(p.z, 5.0);
}

TEST(Camera, RightIsPlusUAndUpIsMinusV) {
  const mm::Camera cam = test_camera();
  const glm::dmat4 w2c = glm::inverse(cam.cam_to_world);
  const mm::Projection right = mm::project(cam.k, w2c, {1, 0, -10});
  const mm::Projection up = mm::project(cam.k, w2c, {0, 1, -10});
  EXPECT_DOUBLE_EQ(right.u, 42.0);  // 32 + 100 * 1 / 10
  EXPECT_DOUBLE_EQ(right.v, 24.0);
  EXPECT_DOUBLE_EQ(up.u, 32.0);
  EXPECT_DOUBLE_EQ(up.v, 14.0);  // up in the world is up in the image: smaller v
}

TEST(Camera, PointsBehindTheCameraHaveNonPositiveDepth) {
  const mm::Camera cam = test_camera();
  EXPECT_LT(mm::project(cam.k, glm::inverse(cam.cam_to_world), {0, 0, 3}).z, 0.0);
}

TEST(Camera, UnprojectInvertsProjectUnderATranslatedRotatedPose) {
  mm::Camera cam = test_camera();
  // Turned 90 degrees left (looking down world -X) and moved to (1, 2, 3).
  cam.cam_to_world = glm::dmat4(glm::dvec4(0, 0, -1, 0), glm::dvec4(0, 1, 0, 0), glm::dvec4(1, 0, 0, 0),
                                glm::dvec4(1, 2, 3, 1));
  const glm::dvec3 world = mm::unproject(cam, 40.5, 10.5, 7.0);
  // Depth 7 straight ahead (-X) of the eye, offset right (camera +X = world -Z) and up.
  EXPECT_NEAR(world.x, 1.0 - 7.0, 1e-12);
  EXPECT_NEAR(world.y, 2.0 + (24.0 - 10.5) / 100.0 * 7.0, 1e-12);
  EXPECT_NEAR(world.z, 3.0 - (40.5 - 32.0) / 100.0 * 7.0, 1e-12);
  const mm::Projection p = mm::project(cam.k, glm::inverse(cam.cam_to_world), world);
  EXPECT_NEAR(p.u, 40.5, 1e-9);
  EXPECT_NEAR(p.v, 10.5, 1e-9);
  EXPECT_NEAR(p.z, 7.0, 1e-9);
}

TEST(Camera, RayDirectionHasCameraSpaceDepthOne) {
  const mm::Camera cam = test_camera();
  const glm::dvec3 d = mm::ray_direction(cam, 0.5, 0.5);
  EXPECT_DOUBLE_EQ(d.z, -1.0);
  EXPECT_DOUBLE_EQ(d.x, (0.5 - 32.0) / 100.0);
  EXPECT_DOUBLE_EQ(d.y, -(0.5 - 24.0) / 100.0);
}

}  // namespace
