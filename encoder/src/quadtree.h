// Quadtree decomposition of a source's morph maps (paper 2.4.1): a block is
// kept whole when, in every target frame, each of its pixels' exact
// displacements lies within `threshold` px of the block's mean displacement.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "mm/enc/correspondence.h"

namespace mm::enc {

struct QuadBlock {
  int x = 0, y = 0, size_log2 = 0;
  std::vector<glm::dvec2> mean;  // mean displacement per target
  glm::dvec4 world{0};           // mean world position of its pixels (w = 0: all sky)
  double disparity = 0;          // mean 1 / depth in the source camera (sky: 0)
  double spread = 0;             // largest deviation from the mean, px
};

std::vector<QuadBlock> quadtree_blocks(const PixelTracks& tracks, double threshold, int max_size_log2);

}  // namespace mm::enc
