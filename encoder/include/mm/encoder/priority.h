// View-independent visible priority (paper 2.4.2): every block of every
// source is ordered once by its depth in one common camera frame, so the
// decoder draws back to front with no depth test. The order stays right
// while the view direction turns by less than 90 degrees from that frame.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "mm/bitstream/syntax.h"
#include "mm/common/camera.h"
#include "mm/core/block_mover.h"

namespace mm::enc {

// Midway between the two keyframe cameras, looking along their mean axis.
struct PriorityFrame {
  glm::dvec3 centre{0};
  glm::dvec3 forward{0, 0, -1};
  // Depth along `forward`; +inf for sky (world.w == 0).
  double depth(const glm::dvec4& world) const;
};

PriorityFrame common_frame(const Camera& a, const Camera& b);

struct PrioritisedBlock {
  bs::Block block;
  glm::dvec4 world{0};  // mean world position of the block's pixels
  double depth = 0;     // in the common frame
};

// Sorts far to near and sets each block's disparity label (relative to the
// nearest block, so the labels mean the same for every source).
void order_back_to_front(std::vector<PrioritisedBlock>& blocks);

// order_back_to_front(), then the stream's drawing order (bs::drawn_before,
// by those labels): the stream does not carry the order, decoders derive it
// from the labels. `root_log2`: the face's max_block_log2.
void sort_into_stream_order(std::vector<PrioritisedBlock>& blocks, int root_log2);

// The encoder's check of the order against a Z-buffer in one in-between
// camera: the pixels where drawing `blocks` in list order (nearest mode)
// shows a different surface than a per-pixel depth test in `camera` would.
// Blocks of one surface (depths within 1/16) count as the same.
std::size_t count_priority_violations(const std::vector<PrioritisedBlock>& blocks, std::uint8_t motion_model,
                                      const Camera& camera, const core::FrameParams& params, int width,
                                      int height);

}  // namespace mm::enc
