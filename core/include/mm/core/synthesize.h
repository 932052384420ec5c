// One in-between frame from a face's blocks and its source keyframes: move
// the blocks, resolve the blend, fill the holes (spec.md section 5).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "mm/core/block_bins.h"
#include "mm/core/block_mover.h"
#include "mm/core/canvas.h"
#include "mm/core/hole_fill.h"
#include "mm/core/worker_pool.h"

namespace mm::core {

struct SynthesisOptions {
  Resampling resampling = Resampling::nearest;
  bool fill = true;
  int threads = 1;  // never changes the output
};

struct SynthesisStats {
  std::size_t blocks = 0;
  std::size_t uncovered = 0;  // before the fill
  bool copied = false;        // a face without blocks: source 0 as it is
  FillStats fill;
};

// Reusable state, so decoding a sequence allocates only for its first frame.
struct SynthesisScratch {
  Canvas canvas;
  FillScratch fill;
  BlockBins bins;
  std::vector<std::size_t> uncovered_per_band;
  WorkerPool pool;
};

SynthesisStats synthesize(const bs::Face& face, std::span<const RgbImage* const> sources,
                          const FrameParams& params, const SynthesisOptions& options,
                          SynthesisScratch& scratch, RgbImage& out);

}  // namespace mm::core
