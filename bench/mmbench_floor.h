// The floor: the least any in-between synthesis from two keyframes must do,
// read both source frames and write one frame. Decode times are given as
// multiples of it.
#pragma once

#include "mm/common/image.h"

namespace mm::bench {

// out[i] = (a[i] + b[i] + 1) >> 1 over the RGB bytes: a plain loop the
// compiler vectorises, so it runs at memory speed.
void average_frames(const RgbImage& a, const RgbImage& b, RgbImage& out);

struct Floor {
  // The frames come from memory: the caches are flushed (by writing a
  // buffer far larger than them) before each run. This is "the floor": a
  // decoder's working set (sources, layers, output, fill state) is many
  // frames, far more than the caches hold.
  double cold_ms = 0;
  // The same pass repeated on frames already in the caches (they fit in this
  // machine's L3 up to 1920x1080), for comparison.
  double hot_ms = 0;
};

// Medians over `reps` runs each, ms.
Floor measure_floor(const RgbImage& a, const RgbImage& b, int reps);

}  // namespace mm::bench
