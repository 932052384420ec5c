// The informative camera of a NODE record (spec.md 3.5) from the encoder's
// camera: intrinsics, and camera-to-world as a 3x4 row-major matrix.
#pragma once

#include "mm/bitstream/syntax.h"
#include "mm/camera.h"

namespace mm::enc {

inline bs::NodeCamera node_camera(const Camera& c) {
  bs::NodeCamera n;
  n.fx = c.k.fx;
  n.fy = c.k.fy;
  n.cx = c.k.cx;
  n.cy = c.k.cy;
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 4; ++col) n.cam_to_world[std::size_t(r * 4 + col)] = c.cam_to_world[col][r];
  return n;
}

}  // namespace mm::enc
