// Quadtree decomposition of a source's morph maps (paper 2.4.1). By
// threshold: a block is kept whole when, in every target frame, each of its
// pixels' exact displacements lies within `threshold` px of the block's mean
// displacement. By rate and distortion (QuadtreeRd): a block is kept whole
// when the error it adds, weighted by how much a misplaced pixel changes the
// picture there (the source's squared gradient), costs less than the bits of
// the blocks that would replace it.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "mm/common/image.h"
#include "mm/encoder/correspondence.h"

namespace mm::enc {

struct QuadBlock {
  int x = 0, y = 0, size_log2 = 0;
  std::vector<glm::dvec2> mean;  // mean displacement per target
  glm::dvec4 world{0};           // mean world position of its pixels (w = 0: all sky)
  double disparity = 0;          // mean 1 / depth in the source camera (sky: 0)
  double spread = 0;             // largest deviation from the mean, px
  double distortion = 0;         // with QuadtreeRd: weighted squared deviation over the shown frames
};

struct QuadtreeRd {
  // Per source pixel: the picture's squared error per squared pixel of
  // misplacement (half the summed squared R, G, B gradient).
  const std::vector<float>* weight = nullptr;
  double lambda = 1.0;      // squared error per bit
  double block_bits = 22;   // what one more block costs in the block list
  int shown_targets = 0;    // targets 0 .. shown_targets - 1 are displayed frames
  double max_spread = 4.0;  // never keep a block whole beyond this, px
};

// With `rd`, `threshold` is not used.
std::vector<QuadBlock> quadtree_blocks(const PixelTracks& tracks, double threshold, int max_size_log2,
                                       const QuadtreeRd* rd = nullptr);

// QuadtreeRd::weight of an image.
std::vector<float> misplacement_weight(const RgbImage& image);

}  // namespace mm::enc
