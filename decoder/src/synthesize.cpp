#include "synthesize.h"

namespace mm::dec {

SynthesisStats synthesize(const bs::Face& face, std::span<const RgbImage* const> sources,
                          const FrameParams& params, const SynthesisOptions& options,
                          SynthesisScratch& scratch, RgbImage& out) {
  SynthesisStats stats;
  stats.blocks = face.blocks.size();
  if (sources.empty()) return stats;
  // A face with nothing to move (a still camera) is its first source.
  if (face.blocks.empty()) {
    out = *sources[0];
    stats.copied = true;
    return stats;
  }
  Canvas& canvas = scratch.canvas;
  canvas.reset(sources[0]->width, sources[0]->height);
  move_blocks(face, sources, params, options.resampling, options.order, canvas);
  stats.uncovered = canvas.resolve(out);
  if (options.fill && stats.uncovered > 0) {
    stats.fill = fill_holes(out, canvas.coverage(), canvas.labels());
  }
  return stats;
}

}  // namespace mm::dec
