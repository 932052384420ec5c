// An mmscene sequence rendered in memory as an encoder FrameSource, so codec
// tests run without files.
#pragma once

#include <memory>
#include <vector>

#include "mm/encoder/sequence_encoder.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"

namespace mm::testing {

struct MuseumSequence {
  std::vector<scene::RenderedFrame> frames;
  std::vector<Camera> cameras;

  enc::FrameSource source() const { return source(0, frames.size()); }

  // Frames first .. first + count - 1 as a sequence of their own (a segment).
  enc::FrameSource source(std::size_t first, std::size_t count) const {
    enc::FrameSource s;
    s.frame_count = count;
    s.width = frames.front().color.width;
    s.height = frames.front().color.height;
    s.camera = [this, first](std::size_t i) { return cameras[first + i]; };
    s.load = [this, first](std::size_t i, RgbImage& c, DepthImage& d) {
      c = frames[first + i].color;
      d = frames[first + i].depth;
    };
    return s;
  }
};

inline std::shared_ptr<MuseumSequence> render_museum_sequence(scene::PathKind path, int path_frames,
                                                              int count, int width, int height) {
  auto seq = std::make_shared<MuseumSequence>();
  const auto poses = scene::make_camera_path(path, path_frames);
  for (int i = 0; i < count; ++i) {
    Camera cam;
    cam.k = scene::default_intrinsics(width, height);
    cam.cam_to_world = poses[std::size_t(i)].cam_to_world;
    seq->cameras.push_back(cam);
    seq->frames.push_back(scene::render_museum(cam, {width, height, 1, 0}));
  }
  return seq;
}

}  // namespace mm::testing
