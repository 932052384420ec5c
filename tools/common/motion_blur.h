// Motion blur (paper 4.2): a frame integrated over its exposure, from N views
// synthesised at evenly spaced instants across it, averaged (a box filter
// in time). Built on the public API: an instant between two coded frames is
// a view of their face at the t between theirs.
#pragma once

#include <cstdint>
#include <string>

#include "mm/common/image.h"
#include "mmdec/mmdec.h"

namespace mm::cli {

// Frame `frame` of the stream averaged over N instants frame - 1/2 + (j +
// 1/2) / N, j = 0 .. N - 1 (instants outside the stream are clamped to its
// ends). Instants between two keyframes with no face between them show the
// nearer one. False with `error` set if a view cannot be made.
bool motion_blurred_frame(MmdecContext* ctx, const MmdecStreamInfo& info, std::uint32_t frame, int n,
                          RgbImage& out, std::string& error);

// Adaptive N (paper 4.2: the sampling rate follows the largest offset of the
// morph map). The rule: D = the largest distance, in pixels, that any block
// travels during frame `frame`'s exposure [frame - 1/2, frame + 1/2] (each
// half measured in the face that spans it, as motion_blurred_frame samples
// it); N = ceil(D / step_px) clamped to [1, max_n], so that consecutive
// sub-frames are at most step_px apart anywhere in the picture. A still
// camera gives D = 0, N = 1. `largest`, if given, receives D.
struct AdaptiveBlur {
  double step_px = 1.0;
  int max_n = 64;
};
int adaptive_sub_frames(MmdecContext* ctx, const MmdecStreamInfo& info, std::uint32_t frame,
                        const AdaptiveBlur& rule, double* largest = nullptr);

}  // namespace mm::cli
