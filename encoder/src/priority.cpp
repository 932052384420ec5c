#include "mm/encoder/priority.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mm/bitstream/block_list.h"
#include "mm/bitstream/fixed_point.h"

namespace mm::enc {

double PriorityFrame::depth(const glm::dvec4& world) const {
  if (world.w == 0) return std::numeric_limits<double>::infinity();
  return glm::dot(glm::dvec3(world) - centre, forward);
}

PriorityFrame common_frame(const Camera& a, const Camera& b) {
  PriorityFrame f;
  f.centre = 0.5 * (glm::dvec3(a.cam_to_world[3]) + glm::dvec3(b.cam_to_world[3]));
  const glm::dvec3 fa = -glm::dvec3(a.cam_to_world[2]), fb = -glm::dvec3(b.cam_to_world[2]);
  const glm::dvec3 mean = fa + fb;
  // Opposite axes have no mean; then priority cannot hold anyway, keep A's.
  f.forward = glm::length(mean) > 1e-9 ? glm::normalize(mean) : glm::normalize(fa);
  return f;
}

void order_back_to_front(std::vector<PrioritisedBlock>& blocks) {
  std::stable_sort(blocks.begin(), blocks.end(), [](const PrioritisedBlock& p, const PrioritisedBlock& q) {
    if (p.depth != q.depth) return p.depth > q.depth;
    if (p.block.source != q.block.source) return p.block.source < q.block.source;
    if (p.block.y != q.block.y) return p.block.y < q.block.y;
    return p.block.x < q.block.x;
  });
  // Labels are disparities relative to the nearest block in front of the
  // common frame; anything at or behind its centre counts as nearest.
  double nearest = std::numeric_limits<double>::infinity();
  for (const PrioritisedBlock& p : blocks)
    if (p.depth > 0) nearest = std::min(nearest, p.depth);
  for (PrioritisedBlock& p : blocks) {
    double d = 0;
    if (std::isinf(p.depth))
      d = 0;
    else if (p.depth <= 0)
      d = 1;
    else
      d = nearest / p.depth;
    p.block.disparity = std::uint16_t(std::lround(std::clamp(d, 0.0, 1.0) * 65535.0));
  }
}

void sort_into_stream_order(std::vector<PrioritisedBlock>& blocks, int root_log2) {
  order_back_to_front(blocks);
  std::stable_sort(blocks.begin(), blocks.end(),
                   [root_log2](const PrioritisedBlock& p, const PrioritisedBlock& q) {
                     return bs::drawn_before(p.block, q.block, root_log2);
                   });
}

std::size_t count_priority_violations(const std::vector<PrioritisedBlock>& blocks, std::uint8_t motion_model,
                                      const Camera& camera, const core::FrameParams& params, int width,
                                      int height) {
  const std::size_t n = std::size_t(width) * std::size_t(height);
  constexpr double kNone = -1;
  std::vector<double> painter(n, kNone), zbuffer(n, std::numeric_limits<double>::infinity());
  const glm::dmat4 to_camera = glm::inverse(camera.cam_to_world);
  for (const PrioritisedBlock& p : blocks) {
    const bs::Block& b = p.block;
    const double depth = p.world.w == 0 ? std::numeric_limits<double>::max() : -(to_camera * p.world).z;
    std::int32_t dx16 = 0, dy16 = 0;
    if (!core::block_displacement(b, width, height, motion_model, params.sources[b.source], dx16, dy16))
      continue;
    const int round = bs::kOffsetOne / 2;
    const std::int64_t dx = (std::int64_t(dx16) + round) >> bs::kOffsetFracBits;
    const std::int64_t dy = (std::int64_t(dy16) + round) >> bs::kOffsetFracBits;
    const int size = 1 << b.size_log2;
    const std::int64_t x0 = std::max<std::int64_t>(b.x + dx, 0), y0 = std::max<std::int64_t>(b.y + dy, 0);
    const std::int64_t x1 = std::min<std::int64_t>(std::min(b.x + size, width) + dx, width);
    const std::int64_t y1 = std::min<std::int64_t>(std::min(b.y + size, height) + dy, height);
    for (std::int64_t y = y0; y < y1; ++y)
      for (std::int64_t x = x0; x < x1; ++x) {
        const std::size_t i = std::size_t(y) * std::size_t(width) + std::size_t(x);
        painter[i] = depth;
        if (depth > 0 && depth < zbuffer[i]) zbuffer[i] = depth;
      }
  }
  std::size_t violations = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (painter[i] == kNone) continue;
    const double a = painter[i], z = zbuffer[i];
    if (a != z && std::abs(a - z) > std::max(a, z) / 16) ++violations;
  }
  return violations;
}

}  // namespace mm::enc
