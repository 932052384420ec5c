// How far a face's blocks travel between two views (mmdec_motion_extent):
// what a player needs to choose how many instants a motion-blurred frame
// averages (paper 4.2: "the sampling rate is determined by the largest offset
// vector from the morph map"). Not part of the decoding process: it measures
// the placement of spec.md 5.1 in floating point.
#pragma once

#include <cstdint>

#include "mm/bitstream/syntax.h"

namespace mm::dec {

// The longest path, in pixels, that any drawn block of `face` (of width x
// height sources) travels while the view goes from t = ta to t = tb
// (1/65536): per block, the length of the polyline through its displacement
// at `steps` + 1 evenly spaced instants; the maximum over blocks. A block
// behind the camera at an instant contributes no segment there.
double largest_block_path(const bs::Face& face, int width, int height, std::uint32_t ta, std::uint32_t tb,
                          int steps);

}  // namespace mm::dec
