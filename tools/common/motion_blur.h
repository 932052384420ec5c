// Motion blur (paper 4.2): a frame integrated over its exposure, from N views
// synthesised at evenly spaced instants across it, averaged (a box filter
// in time). Built on the public API: an instant between two coded frames is
// a view of their face at the t between theirs.
#pragma once

#include <string>

#include "mm/image.h"
#include "mmdec/mmdec.h"

namespace mm::cli {

// Frame `frame` of the stream averaged over N instants frame - 1/2 + (j +
// 1/2) / N, j = 0 .. N - 1 (instants outside the stream are clamped to its
// ends). Instants between two keyframes with no face between them show the
// nearer one. False with `error` set if a view cannot be made.
bool motion_blurred_frame(MmdecContext* ctx, const MmdecStreamInfo& info, std::uint32_t frame, int n,
                          RgbImage& out, std::string& error);

}  // namespace mm::cli
