// A 2D lattice of the museum scene (mmscene --path grid): every position of
// a cols x rows grid rendered, and the encoder's source over it, for tests
// and benchmarks of lattices (paper Figure 10).
#pragma once

#include <utility>
#include <vector>

#include "mm/encoder/source.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"

namespace mm::testing {

struct MuseumLattice {
  std::vector<scene::RenderedFrame> frames;
  std::vector<Camera> cameras;
  std::vector<scene::PathFrame> poses;

  // The source reads the frames in place: the lattice must outlive it.
  enc::FrameSource source() const {
    enc::FrameSource s;
    s.frame_count = frames.size();
    s.width = frames[0].color.width;
    s.height = frames[0].color.height;
    s.camera = [this](std::size_t i) { return cameras[i]; };
    s.load = [this](std::size_t i, RgbImage& c, DepthImage& d) {
      c = frames[i].color;
      d = frames[i].depth;
    };
    s.lattice = [this](std::size_t i) { return std::pair{poses[i].lattice_col, poses[i].lattice_row}; };
    return s;
  }
};

inline MuseumLattice render_museum_lattice(int cols, int rows, int width, int height) {
  MuseumLattice l;
  l.poses = scene::make_camera_path(scene::PathKind::grid, cols * rows, {cols, rows});
  for (const auto& p : l.poses) {
    Camera c;
    c.k = scene::default_intrinsics(width, height);
    c.cam_to_world = p.cam_to_world;
    l.cameras.push_back(c);
    l.frames.push_back(scene::render_museum(c, {width, height, 1, 0}));
  }
  return l;
}

}  // namespace mm::testing
