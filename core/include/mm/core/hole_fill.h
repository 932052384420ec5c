// Fills the pixels no block reached (spec.md 5.4). Each uncovered pixel looks
// along its row and column for the nearest covered pixel in each of the four
// directions, keeps only those on the farthest surface among them, and takes
// their inverse-distance-weighted mean. Cracks between blocks of one surface
// close with that surface; disocclusions fill from the background side,
// never by smearing the occluder across them. Pixels that see no covered
// pixel in any direction wait for a further pass over the filled frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mm/common/image.h"

namespace mm::core {

struct FillStats {
  std::size_t holes = 0;   // uncovered pixels before the fill
  std::size_t rounds = 0;  // passes made; 0 when there was nothing to fill
};

// One hole of a pass: its pixel, its four candidates and what it becomes.
struct FillHole {
  std::uint32_t index;
  std::int32_t candidate[4];  // left, right, up, down: a pixel index, or -1
  std::uint8_t rgb[3];
  std::uint8_t filled;
  std::uint16_t label;
};

// Working memory of the fill, kept between frames so a decoder in steady
// state does not allocate per frame. Its size follows the holes, not the
// frame (plus two rows).
struct FillScratch {
  std::vector<FillHole> holes;
  std::vector<std::int32_t> up_in_column, down_in_column;
};

// `coverage` and `labels` (one per pixel) are updated as pixels are filled.
FillStats fill_holes(RgbImage& image, std::vector<std::uint8_t>& coverage, std::vector<std::uint16_t>& labels,
                     FillScratch& scratch);

// The same with scratch of its own, for one-off use (tests, references).
FillStats fill_holes(RgbImage& image, std::vector<std::uint8_t>& coverage,
                     std::vector<std::uint16_t>& labels);

}  // namespace mm::core
