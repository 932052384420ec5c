// Record fields every stream writer fills the same way from its source: the
// sequence header's sizes and rate, and a node's informative camera.
#pragma once

#include <cstddef>
#include <cstdint>

#include "mm/bitstream/syntax.h"
#include "mm/common/camera.h"
#include "mm/encoder/sequence_encoder.h"

namespace mm::enc {

// SEQH (spec.md 3.4) for `source` with `nodes` node ids and `faces` face ids;
// flags are left for the caller.
inline bs::SequenceHeader sequence_header(const FrameSource& source, std::uint32_t fps_num,
                                          std::uint32_t fps_den, std::size_t nodes, std::size_t faces) {
  bs::SequenceHeader header;
  header.width = std::uint32_t(source.width);
  header.height = std::uint32_t(source.height);
  header.frame_rate_num = fps_num;
  header.frame_rate_den = fps_den;
  header.frame_count = std::uint32_t(source.frame_count);
  header.node_count = std::uint32_t(nodes);
  header.face_count = std::uint32_t(faces);
  return header;
}

// The informative camera of a NODE record (spec.md 3.5): intrinsics, and
// camera-to-world as a 3x4 row-major matrix.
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
