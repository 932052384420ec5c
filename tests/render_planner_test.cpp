// Rendering less (issue 18): the render planner. unseen_pixels against a
// visibility truth computed here independently (its own projection maths, from
// keyframes rendered at 4x the resolution), the forward splat against the
// exact mode, and plan_renders' keyframes on still, slow and fast cameras.
#include "mm/encoder/render_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <stdexcept>
#include <vector>

#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"

namespace {

using mm::scene::PathKind;

// Frame i of an n-frame mmscene path, seen at `scale` times w x h.
mm::Camera path_camera(PathKind kind, int n, int i, int w, int h, int scale = 1) {
  mm::Camera cam;
  cam.k = mm::scene::default_intrinsics(w, h);
  cam.k.fx *= scale;
  cam.k.fy *= scale;
  cam.k.cx *= scale;
  cam.k.cy *= scale;
  cam.cam_to_world = mm::scene::make_camera_path(kind, n)[std::size_t(i)].cam_to_world;
  return cam;
}

mm::DepthImage render_depth(const mm::Camera& cam, int w, int h, bool open_sky) {
  mm::scene::RenderSettings s;
  s.width = w;
  s.height = h;
  s.threads = 2;
  s.open_sky = open_sky;
  return mm::scene::render_museum(cam, s).depth;
}

std::size_t count(const std::vector<std::uint8_t>& mask) {
  std::size_t n = 0;
  for (std::uint8_t m : mask) n += m != 0;
  return n;
}

// |a and b|, |a and not b|.
std::size_t both(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += a[i] && b[i];
  return n;
}
std::size_t only_first(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += a[i] && !b[i];
  return n;
}

// A keyframe for the truth: its camera at 4x the resolution and that depth.
struct HighRes {
  static constexpr int kScale = 4;
  mm::Camera camera;
  mm::DepthImage depth;
};

// Whether `src` sees the target's pixel whose world point (or, for sky, world
// direction, w = 0) is p. Written from spec.md 2.2, not from camera.h. Seen:
// the high-resolution pixel p lands in (1/8 of a target pixel from the landing
// position at most) has p's depth within 1% (for sky: is sky).
bool truth_sees(const HighRes& src, const glm::dvec4& p) {
  const glm::dvec4 c = glm::inverse(src.camera.cam_to_world) * p;
  const double z = -c.z;  // planar depth in the source (a direction: its forward part)
  if (z <= 0) return false;
  const double u = src.camera.k.cx + src.camera.k.fx * c.x / z,
               v = src.camera.k.cy - src.camera.k.fy * c.y / z;
  if (u < 0 || v < 0 || u >= src.depth.width || v >= src.depth.height) return false;
  const double d = src.depth.at(int(std::floor(u)), int(std::floor(v)));
  return p.w == 0 ? std::isinf(d) : std::abs(d - z) <= 0.01 * z;
}

// 1 where neither keyframe sees the target's pixel, by truth_sees.
std::vector<std::uint8_t> truth_unseen(const mm::DepthImage& depth, const mm::Camera& cam,
                                       const std::vector<HighRes>& sources) {
  std::vector<std::uint8_t> out(depth.values.size(), 0);
  for (int y = 0; y < depth.height; ++y) {
    for (int x = 0; x < depth.width; ++x) {
      const double z = depth.at(x, y), u = x + 0.5, v = y + 0.5;
      // The pixel centre at planar depth z in camera space (x right, y up, -z ahead); sky: its direction.
      const glm::dvec3 ray((u - cam.k.cx) / cam.k.fx, (cam.k.cy - v) / cam.k.fy, -1.0);
      const glm::dvec4 p = std::isinf(z) ? cam.cam_to_world * glm::dvec4(ray, 0.0)
                                         : cam.cam_to_world * glm::dvec4(ray * z, 1.0);
      bool seen = false;
      for (const HighRes& s : sources) seen = seen || truth_sees(s, p);
      out[std::size_t(y) * std::size_t(depth.width) + std::size_t(x)] = seen ? 0 : 1;
    }
  }
  return out;
}

// An in-between and its two keyframes on an mmscene path, rendered.
struct Arc {
  int w, h;
  mm::Camera target;
  mm::DepthImage target_depth;
  std::vector<mm::DepthImage> key_depth;
  std::vector<mm::enc::DepthView> keys;  // native resolution, for the planner
  std::vector<HighRes> truth_keys;       // 4x, for the truth
};

Arc make_arc(PathKind kind, int n, int a, int f, int b, int w, int h, bool open_sky) {
  Arc arc{w, h, path_camera(kind, n, f, w, h), {}, {}, {}, {}};
  arc.target_depth = render_depth(arc.target, w, h, open_sky);
  for (int k : {a, b}) arc.key_depth.push_back(render_depth(path_camera(kind, n, k, w, h), w, h, open_sky));
  for (int j = 0; j < 2; ++j)
    arc.keys.push_back({&arc.key_depth[std::size_t(j)], path_camera(kind, n, j ? b : a, w, h)});
  for (int k : {a, b}) {
    HighRes hr;
    const int s = HighRes::kScale;
    hr.camera = path_camera(kind, n, k, w, h, s);
    hr.depth = render_depth(hr.camera, w * s, h * s, open_sky);
    arc.truth_keys.push_back(std::move(hr));
  }
  return arc;
}

std::vector<std::uint8_t> planner_unseen(const Arc& arc, bool exact, int step = 1) {
  mm::enc::VisibilityOptions o;
  o.sample_step = step;
  std::vector<std::uint8_t> unseen;
  mm::enc::unseen_pixels(exact ? &arc.target_depth : nullptr, arc.target, arc.w, arc.h, arc.keys, o, unseen);
  return unseen;
}

TEST(RenderPlanner, ASourcesOwnCameraSeesEverything) {
  const int w = 96, h = 64;
  for (bool open_sky : {false, true}) {
    const mm::Camera cam = path_camera(PathKind::walk, 9, 5, w, h);
    const mm::DepthImage depth = render_depth(cam, w, h, open_sky);
    std::size_t sky = 0;
    for (float d : depth.values) sky += std::isinf(d);
    if (open_sky) {
      EXPECT_GT(sky, std::size_t(w * h / 50)) << "the open-sky view shows too little sky to test";
    }
    const std::vector<mm::enc::DepthView> sources = {{&depth, cam}};
    for (int step : {1, 3}) {
      mm::enc::VisibilityOptions o;
      o.sample_step = step;
      std::vector<std::uint8_t> unseen;
      mm::enc::unseen_pixels(&depth, cam, w, h, sources, o, unseen);
      ASSERT_EQ(unseen.size(), std::size_t(w * h));
      EXPECT_EQ(count(unseen), 0u) << "exact, sky " << open_sky << ", step " << step;
      mm::enc::unseen_pixels(nullptr, cam, w, h, sources, o, unseen);
      EXPECT_EQ(count(unseen), 0u) << "forward splat, sky " << open_sky << ", step " << step;
    }
  }
}

TEST(RenderPlanner, NoSourceSeesNothing) {
  const int w = 32, h = 24;
  const mm::Camera cam = path_camera(PathKind::walk, 9, 5, w, h);
  const mm::DepthImage depth = render_depth(cam, w, h, true);
  std::vector<std::uint8_t> unseen;
  mm::enc::unseen_pixels(&depth, cam, w, h, {}, {}, unseen);
  EXPECT_EQ(count(unseen), std::size_t(w * h));
  EXPECT_THROW(mm::enc::unseen_pixels(&depth, cam, w + 1, h, {}, {}, unseen), std::invalid_argument);
  EXPECT_THROW(mm::enc::unseen_pixels(&depth, cam, w, h, {{nullptr, cam}}, {}, unseen),
               std::invalid_argument);
}

// `mask` eroded by one pixel: 1 where the pixel and its 8 neighbours are 1.
std::vector<std::uint8_t> eroded(const std::vector<std::uint8_t>& mask, int w, int h) {
  std::vector<std::uint8_t> out(mask.size(), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool all = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          all = all && mask[std::size_t(std::clamp(y + dy, 0, h - 1)) * std::size_t(w) +
                            std::size_t(std::clamp(x + dx, 0, w - 1))];
      out[std::size_t(y) * std::size_t(w) + std::size_t(x)] = all;
    }
  return out;
}

// The exact mode against the truth (the nearest pixel of keyframes rendered
// at 4x, depth within 1%). By design it gives a keyframe pixel up to one
// pixel from the landing position the benefit of the doubt (robust at
// edges), so it leaves out a rim of up to about a pixel around each unseen
// region: it must flag at least 98% of the truth eroded by one pixel, and at
// most 0.5% of the frame that the truth sees (thin features that the
// keyframes' pixel centres miss).
void expect_close_to_truth(const Arc& arc, const char* what) {
  const std::vector<std::uint8_t> planner = planner_unseen(arc, true);
  const std::vector<std::uint8_t> truth = truth_unseen(arc.target_depth, arc.target, arc.truth_keys);
  const std::vector<std::uint8_t> core = eroded(truth, arc.w, arc.h);
  const double frame = double(arc.w * arc.h);
  ASSERT_GT(double(count(core)), 0.001 * frame) << what << ": too few unseen pixels to test";
  EXPECT_GE(double(both(planner, core)), 0.98 * double(count(core)))
      << what << ": planner " << count(planner) << ", truth " << count(truth) << ", eroded " << count(core);
  EXPECT_LE(double(only_first(planner, truth)), 0.005 * frame)
      << what << ": planner " << count(planner) << ", truth " << count(truth);
}

TEST(RenderPlanner, ExactModeMatchesTheTruth) {
  expect_close_to_truth(make_arc(PathKind::walk, 9, 0, 4, 8, 160, 96, false), "walk");
  expect_close_to_truth(make_arc(PathKind::dolly, 9, 0, 4, 8, 160, 96, true), "dolly, open sky");
  expect_close_to_truth(make_arc(PathKind::orbit, 5, 0, 2, 4, 160, 96, true), "orbit, open sky");
  expect_close_to_truth(make_arc(PathKind::slide, 5, 0, 2, 4, 160, 96, true), "slide, open sky");
}

TEST(RenderPlanner, WhatLiesOutsideTheSourceIsUnseen) {
  // One source, 12.5 degrees to the right of the target: a strip on the left
  // of the target is outside it, though the floor, walls and sky go on there.
  Arc arc = make_arc(PathKind::pan, 9, 0, 2, 8, 160, 96, true);
  arc.keys.pop_back();
  arc.truth_keys.pop_back();
  expect_close_to_truth(arc, "pan, one source");
  const std::vector<std::uint8_t> truth = truth_unseen(arc.target_depth, arc.target, arc.truth_keys);
  const std::vector<std::uint8_t> forward = planner_unseen(arc, false), core = eroded(truth, arc.w, arc.h);
  EXPECT_GT(count(truth), std::size_t(arc.w * arc.h / 10));
  EXPECT_GE(double(both(forward, core)), 0.98 * double(count(core))) << "forward " << count(forward);
  EXPECT_LE(double(only_first(forward, truth)), 0.005 * arc.w * arc.h) << "forward " << count(forward);
}

TEST(RenderPlanner, SampleStepScalesTheCount) {
  const Arc arc = make_arc(PathKind::walk, 9, 0, 4, 8, 160, 96, false);
  const double full = double(count(planner_unseen(arc, true)));
  const double coarse = double(count(planner_unseen(arc, true, 2)));
  EXPECT_NEAR(coarse, full, 0.15 * full);
}

// Forward splat (no target depth): at most `most_share` of the frame on a
// rotation or a small slide (where the exact mode finds next to nothing).
void expect_forward_small(const Arc& arc, double most_share, const char* what) {
  const std::vector<std::uint8_t> forward = planner_unseen(arc, false);
  EXPECT_LE(double(count(forward)), most_share * double(arc.w * arc.h))
      << what << ": forward " << count(forward);
}

// On a long arc: at least 90% of what the exact mode flags, and at most 2% of
// the frame besides (cracks, surfaces it cannot tell are joined).
void expect_forward_contains_exact(const Arc& arc, const char* what) {
  const std::vector<std::uint8_t> exact = planner_unseen(arc, true), forward = planner_unseen(arc, false);
  ASSERT_GT(count(exact), std::size_t(arc.w * arc.h / 100)) << what;
  EXPECT_GE(double(both(forward, exact)), 0.9 * double(count(exact)))
      << what << ": exact " << count(exact) << ", forward " << count(forward);
  EXPECT_LE(double(only_first(forward, exact)), 0.02 * arc.w * arc.h)
      << what << ": exact " << count(exact) << ", forward " << count(forward);
}

TEST(RenderPlanner, ForwardSplatFollowsTheExactMode) {
  expect_forward_small(make_arc(PathKind::pan, 9, 0, 1, 2, 160, 96, true), 0.002, "pan");
  expect_forward_small(make_arc(PathKind::slide, 9, 0, 1, 2, 160, 96, false), 0.01, "slide");
  expect_forward_contains_exact(make_arc(PathKind::walk, 9, 0, 4, 8, 160, 96, false), "walk");
  expect_forward_contains_exact(make_arc(PathKind::orbit, 5, 0, 2, 4, 160, 96, true), "orbit, open sky");
}

// Cameras and depth for plan_renders, counting depth reads.
struct Sequence {
  std::function<mm::Camera(std::size_t)> camera;
  int w = 96, h = 64;
  std::size_t reads = 0;
  mm::DepthImage depth(std::size_t i) {
    ++reads;
    return render_depth(camera(i), w, h, false);
  }
};

Sequence path_sequence(PathKind kind, int path_frames, int w = 96, int h = 64) {
  return {[=](std::size_t i) { return path_camera(kind, path_frames, int(i), w, h); }, w, h};
}

// Standing at the still path's spot, turning left by degrees(i).
Sequence turning(const std::function<double(std::size_t)>& degrees) {
  return {[=](std::size_t i) {
            mm::Camera c = path_camera(PathKind::still, 1, 0, 96, 64);
            c.cam_to_world = glm::rotate(c.cam_to_world, glm::radians(degrees(i)), glm::dvec3(0, 1, 0));
            return c;
          },
          96, 64};
}

mm::enc::RenderPlan plan(Sequence& seq, std::size_t frames, int max_keyint) {
  mm::enc::RenderPlanSettings s;
  s.max_keyint = max_keyint;
  return mm::enc::plan_renders(
      frames, seq.w, seq.h, seq.camera, [&](std::size_t i) { return seq.depth(i); }, s);
}

void expect_well_formed(const mm::enc::RenderPlan& p, std::size_t frames, int max_keyint,
                        std::size_t pixels) {
  ASSERT_GE(p.keyframes.size(), 2u);
  EXPECT_EQ(p.keyframes.front(), 0u);
  EXPECT_EQ(p.keyframes.back(), frames - 1);
  for (std::size_t i = 1; i < p.keyframes.size(); ++i) {
    EXPECT_GT(p.keyframes[i], p.keyframes[i - 1]);
    EXPECT_LE(p.keyframes[i] - p.keyframes[i - 1], std::size_t(max_keyint));
  }
  ASSERT_EQ(p.unseen.size(), frames);
  std::size_t sum = 0;
  for (std::size_t u : p.unseen) sum += u;
  for (std::size_t k : p.keyframes) EXPECT_EQ(p.unseen[k], 0u);
  EXPECT_EQ(p.pixels_to_render, p.keyframes.size() * pixels + sum);
}

TEST(RenderPlanner, PlanIsWellFormedAndConsistent) {
  Sequence seq = path_sequence(PathKind::orbit, 12);
  const mm::enc::RenderPlan p = plan(seq, 12, 4);
  expect_well_formed(p, 12, 4, 96 * 64);
  EXPECT_LE(seq.reads, 12u) << "a frame's depth was read twice";
  EXPECT_GT(p.visibility_passes, 0u);
  // An in-between's count is its unseen pixels against its two keyframes.
  const std::size_t a = p.keyframes[0], b = p.keyframes[1];
  ASSERT_GT(b, a + 1);
  const mm::DepthImage da = seq.depth(a), db = seq.depth(b), df = seq.depth(a + 1);
  std::vector<std::uint8_t> unseen;
  mm::enc::unseen_pixels(&df, seq.camera(a + 1), 96, 64, {{&da, seq.camera(a)}, {&db, seq.camera(b)}}, {},
                         unseen);
  EXPECT_EQ(p.unseen[a + 1], count(unseen));
}

// The last arc may be one frame long (an 8-frame Blender orbit planned 0, 6
// and then had only frame 7 left): its only candidate is still evaluated.
TEST(RenderPlanner, ArcsOfOneFrame) {
  Sequence two = path_sequence(PathKind::orbit, 2);
  const mm::enc::RenderPlan p = plan(two, 2, 8);
  EXPECT_EQ(p.keyframes, (std::vector<std::size_t>{0, 1}));
  Sequence seq = path_sequence(PathKind::orbit, 12);
  expect_well_formed(plan(seq, 12, 1), 12, 1, 96 * 64);  // every frame a keyframe
}

// The pixels an arc renders: its end keyframe and its in-betweens' unseen.
std::size_t arc_pixels(Sequence& seq, std::size_t k, std::size_t b) {
  std::size_t total = std::size_t(seq.w) * std::size_t(seq.h);
  const mm::DepthImage dk = seq.depth(k), db = seq.depth(b);
  std::vector<std::uint8_t> unseen;
  for (std::size_t f = k + 1; f < b; ++f) {
    const mm::DepthImage df = seq.depth(f);
    mm::enc::unseen_pixels(&df, seq.camera(f), seq.w, seq.h, {{&dk, seq.camera(k)}, {&db, seq.camera(b)}}, {},
                           unseen);
    total += count(unseen);
  }
  return total;
}

// The last frame is a keyframe whatever it costs, so a greedy walk can end on
// a short arc (a walk of 17 frames planned 0, 15, 16): the plan ends that way
// only where reaching the last frame at once renders more.
TEST(RenderPlanner, NoShortLastArcThatCostsMore) {
  for (int frames : {17, 24}) {
    Sequence seq = path_sequence(PathKind::walk, frames, 80, 48);
    const std::vector<std::size_t> keys = plan(seq, std::size_t(frames), 64).keyframes;
    ASSERT_GE(keys.size(), 2u);
    if (keys.size() < 3) continue;
    const std::size_t a = keys[keys.size() - 3], b = keys[keys.size() - 2], last = keys.back();
    if (last - b > b - a) continue;
    EXPECT_LT(arc_pixels(seq, a, b) + arc_pixels(seq, b, last), arc_pixels(seq, a, last))
        << frames << " frames: ends " << a << ", " << b << ", " << last;
  }
}

TEST(RenderPlanner, StillCameraNeedsFirstAndLastOnly) {
  Sequence seq = path_sequence(PathKind::still, 40, 64, 40);
  const mm::enc::RenderPlan p = plan(seq, 40, 8);  // longer than max_keyint: still frames do not count
  EXPECT_EQ(p.keyframes, (std::vector<std::size_t>{0, 39}));
  EXPECT_EQ(p.visibility_passes, 0u);
  EXPECT_EQ(p.pixels_to_render, 2u * 64 * 40);
  EXPECT_EQ(seq.reads, 0u);
  Sequence one = path_sequence(PathKind::still, 1, 64, 40);
  EXPECT_EQ(plan(one, 1, 8).keyframes, (std::vector<std::size_t>{0}));
}

TEST(RenderPlanner, NoKeyframeBeforeTheCameraMovesOrAfterItStops) {
  // Still for frames 0..9, turning 10 degrees a frame over 10..21, still again
  // from 21 on; both still runs are longer than max_keyint.
  Sequence seq = turning([](std::size_t i) { return 10.0 * double(std::clamp<std::size_t>(i, 9, 21) - 9); });
  const mm::enc::RenderPlan p = plan(seq, 40, 8);
  ASSERT_GE(p.keyframes.size(), 3u);
  EXPECT_GT(p.keyframes[1], 9u) << "a keyframe before the camera moved";
  for (std::size_t i = 1; i + 1 < p.keyframes.size(); ++i) {
    EXPECT_LE(p.keyframes[i], 21u) << "a keyframe after the camera stopped";
    EXPECT_LE(p.keyframes[i] - std::max<std::size_t>(p.keyframes[i - 1], 9), 8u);
  }
  EXPECT_EQ(p.keyframes.back(), 39u);
  for (std::size_t f = 22; f < 39; ++f) EXPECT_EQ(p.unseen[f], 0u) << f;
}

TEST(RenderPlanner, FasterCameraGetsMoreKeyframes) {
  // Turning on the spot: an in-between is seen while its keyframes' views
  // (60 degrees wide) overlap it; 57.5 degrees in all needs one arc or two,
  // 230 degrees at least four.
  Sequence slow = turning([](std::size_t i) { return 2.5 * double(i); });
  Sequence fast = turning([](std::size_t i) { return 10.0 * double(i); });
  const mm::enc::RenderPlan ps = plan(slow, 24, 64), pf = plan(fast, 24, 64);
  expect_well_formed(ps, 24, 64, 96 * 64);
  expect_well_formed(pf, 24, 64, 96 * 64);
  EXPECT_GE(pf.keyframes.size(), 5u);
  EXPECT_LE(ps.keyframes.size(), 3u);
  EXPECT_GT(pf.pixels_to_render, ps.pixels_to_render);
  // On a museum path the same: the whole 40-degree orbit in 16 frames, and its first quarter.
  Sequence orbit_fast = path_sequence(PathKind::orbit, 16), orbit_slow = path_sequence(PathKind::orbit, 64);
  const mm::enc::RenderPlan of = plan(orbit_fast, 16, 64), os = plan(orbit_slow, 16, 64);
  EXPECT_GE(of.keyframes.size(), os.keyframes.size());
  EXPECT_GT(of.pixels_to_render, os.pixels_to_render);
}

// The pixels rendered per frame by the arc from keyframe a to keyframe b.
double cost_per_frame(Sequence& seq, std::size_t a, std::size_t b) {
  const mm::DepthImage da = seq.depth(a), db = seq.depth(b);
  double pixels = double(seq.w * seq.h);
  for (std::size_t f = a + 1; f < b; ++f) {
    const mm::DepthImage df = seq.depth(f);
    std::vector<std::uint8_t> unseen;
    mm::enc::unseen_pixels(&df, seq.camera(f), seq.w, seq.h, {{&da, seq.camera(a)}, {&db, seq.camera(b)}}, {},
                           unseen);
    pixels += double(count(unseen));
  }
  return pixels / double(b - a);
}

TEST(RenderPlanner, TheFirstArcCostsLeastPerFrame) {
  // Turning 5 degrees a frame: no power of two is the best arc.
  Sequence seq = turning([](std::size_t i) { return 5.0 * double(i); });
  const mm::enc::RenderPlan p = plan(seq, 40, 64);
  const std::size_t b = p.keyframes.at(1);
  ASSERT_GT(b, 2u);
  const double best = cost_per_frame(seq, 0, b);
  EXPECT_LE(best, cost_per_frame(seq, 0, b - 1)) << "b = " << b;
  EXPECT_LE(best, cost_per_frame(seq, 0, b + 1)) << "b = " << b;
}

TEST(RenderPlanner, NeedsDepth) {
  const auto camera = [](std::size_t i) { return path_camera(PathKind::walk, 8, int(i), 32, 24); };
  EXPECT_THROW(mm::enc::plan_renders(8, 32, 24, camera, {}, {}), std::invalid_argument);
  const auto wrong_size = [](std::size_t) { return mm::DepthImage(16, 16); };
  EXPECT_THROW(mm::enc::plan_renders(8, 32, 24, camera, wrong_size, {}), std::invalid_argument);
}

}  // namespace
