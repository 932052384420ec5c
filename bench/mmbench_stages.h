// Where a decoded in-between's time goes: synthesize's stages run one by
// one (clear the layers, draw the blocks, merge the layers, fill the holes)
// on one thread, each timed on its own, on a real encoded arc.
#pragma once

#include <string>
#include <vector>

#include "mm/core/block_mover.h"
#include "mm/encoder/arc_encoder.h"

namespace mm::bench {

struct StageTimes {
  std::string path, mode;
  int width = 0, height = 0;
  double threshold = 0;
  std::size_t blocks = 0;
  double hole_share = 0;  // uncovered pixels before the fill, over all pixels
  // Per in-between, medians, CPU time of this thread, ms.
  double reset_ms = 0, draw_ms = 0, merge_ms = 0, fill_ms = 0;
  double total_ms() const { return reset_ms + draw_ms + merge_ms + fill_ms; }
};

StageTimes measure_stages(const enc::ArcEncoding& encoding, const RgbImage* const sources[2],
                          const std::vector<core::FrameParams>& params, core::Resampling mode, int reps);

// Per size and mode, the paths combined (means), then each row.
void print_stages(const std::vector<StageTimes>& stages);

}  // namespace mm::bench
