// Rendering less (issue 18): a subset of pixels (render_museum with a mask),
// the rays it casts, the depth-only pass, and the optional view-dependent
// material (--glossy).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"

namespace {

using mm::scene::RenderSettings;

mm::Camera path_camera(mm::scene::PathKind kind, int frames, int i, int w, int h) {
  mm::Camera cam;
  cam.k = mm::scene::default_intrinsics(w, h);
  cam.cam_to_world = mm::scene::make_camera_path(kind, frames)[std::size_t(i)].cam_to_world;
  return cam;
}

RenderSettings settings(int w, int h, int k) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.supersample = k;
  s.threads = 2;
  return s;
}

bool same_pixel(const mm::scene::RenderedFrame& a, const mm::scene::RenderedFrame& b, int x, int y) {
  const std::uint8_t* p = a.color.at(x, y);
  const std::uint8_t* q = b.color.at(x, y);
  const float da = a.depth.at(x, y), db = b.depth.at(x, y);
  return p[0] == q[0] && p[1] == q[1] && p[2] == q[2] && (da == db || (std::isinf(da) && std::isinf(db)));
}

// Rays per rendered pixel: K*K (the middle sample of an odd K is the depth
// ray), K*K + 1 for even K.
std::uint64_t rays_per_pixel(int k) {
  return std::uint64_t(k * k + (k % 2 == 0 ? 1 : 0));
}

TEST(SceneSubset, FullMaskIsTheDefaultRender) {
  for (int k : {1, 2, 3}) {
    const int w = 80, h = 48;
    const mm::Camera cam = path_camera(mm::scene::PathKind::walk, 5, 2, w, h);
    RenderSettings s = settings(w, h, k);
    s.open_sky = k == 2;
    const auto full = mm::scene::render_museum(cam, s);
    EXPECT_TRUE(full.alpha.empty());
    EXPECT_EQ(full.rays, std::uint64_t(w * h) * rays_per_pixel(k)) << "K=" << k;
    const std::vector<std::uint8_t> all(std::size_t(w * h), 255);
    const auto masked = mm::scene::render_museum(cam, s, all);
    ASSERT_EQ(masked.alpha.size(), std::size_t(w * h));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        ASSERT_TRUE(same_pixel(full, masked, x, y)) << x << "," << y << " K=" << k;
        ASSERT_EQ(masked.alpha[std::size_t(y * w + x)], 255);
      }
    EXPECT_EQ(masked.rays, full.rays);
    // glossy = false explicitly is the same render.
    RenderSettings plain = s;
    plain.glossy = false;
    const auto again = mm::scene::render_museum(cam, plain);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) ASSERT_TRUE(same_pixel(full, again, x, y));
  }
}

TEST(SceneSubset, MaskedPixelsEqualTheFullRenderAndNothingElseIsRendered) {
  const int w = 96, h = 64;
  for (int k : {1, 2, 3}) {
    const mm::Camera cam = path_camera(mm::scene::PathKind::orbit, 9, 4, w, h);
    const RenderSettings s = settings(w, h, k);
    const auto full = mm::scene::render_museum(cam, s);
    std::vector<std::uint8_t> mask(std::size_t(w * h), 0);
    std::uint64_t count = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        // A block, a diagonal line and scattered pixels.
        const bool on = (x >= 20 && x < 50 && y >= 10 && y < 30) || x == y || (x * 7 + y * 13) % 17 == 0;
        mask[std::size_t(y * w + x)] = on ? 255 : 0;
        count += on;
      }
    const auto part = mm::scene::render_museum(cam, s, mask);
    EXPECT_EQ(part.rays, count * rays_per_pixel(k)) << "K=" << k;
    if (k % 2 == 1) {
      EXPECT_EQ(part.rays, count * std::uint64_t(k * k));
    }
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = std::size_t(y * w + x);
        if (mask[i]) {
          ASSERT_TRUE(same_pixel(full, part, x, y)) << x << "," << y;
          ASSERT_EQ(part.alpha[i], 255);
        } else {
          const std::uint8_t* p = part.color.at(x, y);
          ASSERT_EQ(p[0] | p[1] | p[2], 0);
          ASSERT_TRUE(std::isinf(part.depth.at(x, y)));
          ASSERT_EQ(part.alpha[i], 0);
        }
      }
  }
  // An empty mask renders nothing.
  const RenderSettings s = settings(w, h, 3);
  const auto none = mm::scene::render_museum(path_camera(mm::scene::PathKind::orbit, 9, 4, w, h), s,
                                             std::vector<std::uint8_t>(std::size_t(w * h), 0));
  EXPECT_EQ(none.rays, 0u);
  EXPECT_THROW(mm::scene::render_museum(path_camera(mm::scene::PathKind::orbit, 9, 4, w, h), s,
                                        std::vector<std::uint8_t>(5, 255)),
               std::invalid_argument);
}

// The cheap depth pass (mmscene --depth-only): the same depth, bit for bit,
// as the full render whatever the colour settings, one ray per pixel.
TEST(SceneSubset, DepthOnlyIsTheFullRendersDepthExactlyWithOneRayPerPixel) {
  const int w = 96, h = 56;
  struct Case {
    mm::scene::PathKind path;
    int frame, k;
    bool sky, glossy, sprite;
  };
  for (const Case& c : {Case{mm::scene::PathKind::walk, 2, 1, false, false, false},
                        Case{mm::scene::PathKind::walk, 4, 3, true, false, false},
                        Case{mm::scene::PathKind::orbit, 7, 2, false, true, false},
                        Case{mm::scene::PathKind::orbit, 3, 3, true, true, false},
                        Case{mm::scene::PathKind::orbit, 5, 2, false, false, true}}) {
    const mm::Camera cam = path_camera(c.path, 9, c.frame, w, h);
    RenderSettings s = settings(w, h, c.k);
    s.open_sky = c.sky;
    s.glossy = c.glossy;
    s.sprite = c.sprite;
    const auto full = mm::scene::render_museum(cam, s);
    for (int threads : {1, 3}) {
      s.threads = threads;
      const auto depth = mm::scene::render_museum_depth(cam, s);
      EXPECT_EQ(depth.rays, std::uint64_t(w * h));
      EXPECT_EQ(depth.color.width * depth.color.height, 0);
      ASSERT_EQ(depth.depth.width, w);
      ASSERT_EQ(depth.depth.height, h);
      ASSERT_EQ(depth.depth.values.size(), full.depth.values.size());
      int sky = 0;
      for (std::size_t i = 0; i < full.depth.values.size(); ++i) {
        const float a = full.depth.values[i], b = depth.depth.values[i];
        ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "pixel " << i << ": " << a << " vs " << b;
        sky += std::isinf(a);
      }
      if (c.sky || c.sprite) {
        EXPECT_GT(sky, 0);
      }
      EXPECT_EQ(depth.alpha, full.alpha);  // the sprite's alpha; empty otherwise
    }
  }
  RenderSettings bad = settings(0, 10, 1);
  EXPECT_THROW(mm::scene::render_museum_depth(path_camera(mm::scene::PathKind::walk, 9, 0, 8, 8), bad),
               std::invalid_argument);
}

// The centre ray's first hit is a sphere, at the rendered depth.
bool sees_sphere(const mm::Camera& cam, int x, int y, float depth) {
  const glm::dvec3 eye(cam.cam_to_world[3]);
  const glm::dvec3 d = mm::ray_direction(cam, x + 0.5, y + 0.5);
  for (const auto& sph : mm::scene::museum_spheres()) {
    const glm::dvec3 oc = eye - sph.center;
    const double a = glm::dot(d, d), b = glm::dot(oc, d), c = glm::dot(oc, oc) - sph.radius * sph.radius;
    const double disc = b * b - a * c;
    if (disc < 0) continue;
    const double t = (-b - std::sqrt(disc)) / a;
    if (std::abs(t - double(depth)) < 1e-4 * std::max(1.0, t)) return true;
  }
  return false;
}

TEST(SceneSubset, GlossyChangesOnlySpherePixelsAndNotDepth) {
  const int w = 160, h = 96;
  for (int frame : {0, 8}) {
    const mm::Camera cam = path_camera(mm::scene::PathKind::orbit, 9, frame, w, h);
    RenderSettings s = settings(w, h, 1);
    const auto plain = mm::scene::render_museum(cam, s);
    s.glossy = true;
    const auto glossy = mm::scene::render_museum(cam, s);
    int sphere_pixels = 0, changed = 0, max_change = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        ASSERT_EQ(plain.depth.at(x, y), glossy.depth.at(x, y));
        const bool sphere = sees_sphere(cam, x, y, plain.depth.at(x, y));
        if (!sphere) {
          ASSERT_TRUE(same_pixel(plain, glossy, x, y)) << "a non-sphere pixel changed: " << x << "," << y;
          continue;
        }
        ++sphere_pixels;
        int d = 0;
        for (int c = 0; c < 3; ++c) d = std::max(d, int(glossy.color.at(x, y)[c]) - int(plain.color.at(x, y)[c]));
        changed += d > 0;
        max_change = std::max(max_change, d);
      }
    std::printf("frame %d: %d sphere pixels, %d brighter with --glossy, by up to %d levels\n", frame,
                sphere_pixels, changed, max_change);
    EXPECT_GT(sphere_pixels, 500);
    EXPECT_GT(changed, 20);
    EXPECT_GE(max_change, 100);
  }
}

// A 1x1 camera at `pose` whose only pixel centre's ray passes exactly through
// `p`: the colour of that surface point as seen from there.
struct PointView {
  std::uint8_t rgb[3];
  bool visible;
};
PointView view_point(const glm::dmat4& pose, const glm::dvec3& p, bool glossy) {
  mm::Camera cam;
  cam.k = mm::scene::default_intrinsics(160, 96);
  cam.cam_to_world = pose;
  const glm::dvec3 pc(glm::inverse(pose) * glm::dvec4(p, 1.0));
  const double z = -pc.z;
  cam.k.cx = 0.5 - cam.k.fx * pc.x / z;
  cam.k.cy = 0.5 + cam.k.fy * pc.y / z;
  RenderSettings s = settings(1, 1, 1);
  s.threads = 1;
  s.glossy = glossy;
  const auto f = mm::scene::render_museum(cam, s);
  PointView v{{f.color.at(0, 0)[0], f.color.at(0, 0)[1], f.color.at(0, 0)[2]},
              z > 0 && std::abs(double(f.depth.at(0, 0)) - z) < 1e-6 * z};
  return v;
}

TEST(SceneSubset, GlossyIsViewDependentLambertianIsNot) {
  // The same sphere points seen from both ends of the orbit (40 degrees apart).
  const auto path = mm::scene::make_camera_path(mm::scene::PathKind::orbit, 2);
  const glm::dmat4 a = path[0].cam_to_world, b = path[1].cam_to_world;
  const glm::dvec3 eye_a(a[3]), eye_b(b[3]);
  int points = 0, lambert_max = 0, glossy_max = 0, glossy_over_20 = 0;
  for (const auto& sph : mm::scene::museum_spheres()) {
    for (int i = 0; i < 24; ++i)
      for (int j = 1; j < 12; ++j) {
        // Off the checker ball's square edges (a hair there flips a square).
        const double lon = 2 * M_PI * (i + 0.37) / 24, lat = M_PI * ((j + 0.29) / 12.0 - 0.5);
        const glm::dvec3 n(std::cos(lat) * std::sin(lon), std::sin(lat), std::cos(lat) * std::cos(lon));
        const glm::dvec3 p = sph.center + sph.radius * n;
        if (glm::dot(n, eye_a - p) <= 0.05 || glm::dot(n, eye_b - p) <= 0.05) continue;
        const PointView la = view_point(a, p, false), lb = view_point(b, p, false);
        if (!la.visible || !lb.visible) continue;
        const PointView ga = view_point(a, p, true), gb = view_point(b, p, true);
        ++points;
        int dl = 0, dg = 0;
        for (int c = 0; c < 3; ++c) {
          dl = std::max(dl, std::abs(int(la.rgb[c]) - int(lb.rgb[c])));
          dg = std::max(dg, std::abs(int(ga.rgb[c]) - int(gb.rgb[c])));
        }
        lambert_max = std::max(lambert_max, dl);
        glossy_max = std::max(glossy_max, dg);
        glossy_over_20 += dg > 20;
      }
  }
  std::printf("%d sphere points seen from both cameras: largest colour difference %d levels (Lambertian), %d "
              "(glossy); %d points differ by more than 20 with --glossy\n",
              points, lambert_max, glossy_max, glossy_over_20);
  EXPECT_GT(points, 50);
  EXPECT_LE(lambert_max, 1);  // a surface point's colour is the same from anywhere
  EXPECT_GT(glossy_max, 20);
  EXPECT_GT(glossy_over_20, 3);
}

}  // namespace
