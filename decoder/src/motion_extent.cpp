#include "motion_extent.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "mm/bitstream/fixed_point.h"
#include "mm/core/block_mover.h"

namespace mm::dec {

double largest_block_path(const bs::Face& face, int width, int height, std::uint32_t ta, std::uint32_t tb,
                          int steps) {
  if (ta == tb) return 0;
  steps = std::max(1, steps);
  // Each instant's parameters as a view at t (no frame's own projective
  // params): the motion a view between two coded frames shows.
  std::vector<core::FrameParams> params;
  for (int k = 0; k <= steps; ++k) {
    const auto t = std::uint32_t(std::lround(ta + (double(tb) - double(ta)) * k / steps));
    params.push_back(core::face_params(face, t, nullptr));
  }
  double largest = 0;
  for (const bs::Block& b : face.blocks) {
    double path = 0, px = 0, py = 0;
    bool have = false;
    for (const core::FrameParams& p : params) {
      std::int32_t x = 0, y = 0;
      if (!core::block_displacement(b, width, height, face.motion_model, p.sources[b.source], x, y)) {
        have = false;  // behind the camera at this instant: the block's path is not drawn there
        continue;
      }
      if (have) path += std::hypot(double(x) - px, double(y) - py);
      px = x;
      py = y;
      have = true;
    }
    largest = std::max(largest, path);
  }
  return largest / bs::kOffsetOne;
}

}  // namespace mm::dec
