// Drawing single pixels into the core's canvas with a depth test, for the
// reference renderers (mm/analysis/reference.h). The normative decoding
// process draws whole block rows in list order and never tests depth
// (spec.md 5.3), so this lives here, not in core/.
#pragma once

#include <cstdint>

#include "mm/core/canvas.h"

namespace mm::analysis {

// Pixel (x, y) of layer `s` set to `rgb` with disparity `label`, unless the
// layer already holds a nearer or equally near one there (a Z-buffer: a
// larger label is nearer). The caller has clipped (x, y) to the canvas.
void splat_nearest(core::Canvas& canvas, int s, int x, int y, const std::uint8_t* rgb, std::uint16_t label);

}  // namespace mm::analysis
