// Encodes a 2D lattice of viewpoints (paper Figure 10, the "virtual
// hologram"): every `step`-th column and row of the lattice (and the last)
// becomes a node, each cell of nodes two triangles (three-source faces), and
// every other view a frame of the triangle that holds it, at its barycentric
// weights. Any view inside the lattice can then be made from its three
// nearest nodes.
#pragma once

#include <cstdint>
#include <vector>

#include "mm/encoder/sequence_encoder.h"

namespace mm::enc {

struct LatticeSettings {
  int step = 2;  // lattice positions from one node to the next, in both directions
  ArcSettings arc = [] {
    ArcSettings a;
    a.motion_model = 1;  // three-source faces are projective (spec.md 3.6)
    return a;
  }();
  KeyframeSettings keyframe;
  // Bitstream 2.0: one geometry per node (GEOM) shared by its triangles,
  // which draw it with each view's exact params (motion_model 2); otherwise
  // every triangle codes its own blocks (motion_model 1).
  bool planar_geometry = true;
  int geometry_max_block_log2 = 7;
  std::uint32_t fps_num = 30, fps_den = 1;
  int zstd_level = 19;
};

struct LatticeStats {
  int cols = 0, rows = 0, node_cols = 0, node_rows = 0;
  std::size_t nodes = 0, faces = 0, blocks = 0;
  std::size_t bytes_total = 0, bytes_keyframes = 0, bytes_maps = 0;
  double seconds = 0;
};

// The source's frames must form a complete lattice: every frame has a
// lattice position (col, row), each of cols x rows positions exactly once.
// Throws std::invalid_argument naming the first problem.
std::vector<std::uint8_t> encode_lattice(const FrameSource& source, const LatticeSettings& settings,
                                         LatticeStats& stats, const EncodeProgress& progress = {});

}  // namespace mm::enc
