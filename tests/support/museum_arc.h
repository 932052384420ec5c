// Renders one arc of an mmscene path in memory: keyframes at frames `first`
// and `first + spacing`, with the cameras (and renders) of the frames between.
// Shared by tests and benchmarks so they measure the same thing.
#pragma once

#include <vector>

#include "mm/encoder/source.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"

namespace mm::testing {

struct MuseumArc {
  std::vector<scene::RenderedFrame> frames;  // first .. first + spacing
  std::vector<Camera> cameras;

  enc::SourceView key(int i) const {
    return {&frames[std::size_t(i)].color, &frames[std::size_t(i)].depth, cameras[std::size_t(i)]};
  }
  enc::SourceView a() const { return key(0); }
  enc::SourceView b() const { return key(int(frames.size()) - 1); }
  std::vector<Camera> inbetween() const { return {cameras.begin() + 1, cameras.end() - 1}; }
};

inline MuseumArc render_museum_arc(scene::PathKind path, int path_frames, int first, int spacing, int width,
                                   int height, int supersample = 1, bool sky = false) {
  MuseumArc arc;
  const auto poses = scene::make_camera_path(path, path_frames);
  scene::RenderSettings rs{width, height, supersample, 0, sky};
  for (int i = first; i <= first + spacing; ++i) {
    Camera cam;
    cam.k = scene::default_intrinsics(width, height);
    cam.cam_to_world = poses[std::size_t(i)].cam_to_world;
    arc.cameras.push_back(cam);
    arc.frames.push_back(scene::render_museum(cam, rs));
  }
  return arc;
}

}  // namespace mm::testing
