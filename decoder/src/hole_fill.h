// Fills the pixels no block reached (spec.md 5.4). Each round fills every
// uncovered pixel that touches a covered one, from its covered 8-neighbours,
// taking only the farthest surface among them: cracks between blocks of one
// surface close with that surface, and disocclusions fill from the
// background, never by smearing the occluder. A round sees only pixels
// covered before it began, so the result does not depend on scan order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mm/image.h"

namespace mm::dec {

struct FillStats {
  std::size_t holes = 0;   // uncovered pixels before the fill
  std::size_t rounds = 0;  // 0 when there was nothing to fill
};

// `coverage` and `labels` (one per pixel) are updated as pixels are filled.
FillStats fill_holes(RgbImage& image, std::vector<std::uint8_t>& coverage,
                     std::vector<std::uint16_t>& labels);

}  // namespace mm::dec
