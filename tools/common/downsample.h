// Anti-aliasing after morphing (paper 3.3): a stream encoded from renders K
// times larger than wanted, unfiltered, is filtered only once its frames are
// made, so interpolation moves sharp samples instead of blurred ones.
#pragma once

#include "mm/common/image.h"

namespace mm::cli {

// The K x K box filter of `image` (whose sides are multiples of k), each
// sample the rounded mean of its K * K samples.
RgbImage box_downsample(const RgbImage& image, int k);

}  // namespace mm::cli
