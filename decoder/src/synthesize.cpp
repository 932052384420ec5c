#include "synthesize.h"

#include <algorithm>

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
  const int layers = int(std::min<std::size_t>(sources.size(), kMaxSources));
  canvas.reset(sources[0]->width, sources[0]->height, layers);
  move_blocks(face, sources, params, options.resampling, canvas);
  std::uint32_t weights[kMaxSources];
  for (int s = 0; s < kMaxSources; ++s) weights[s] = params.sources[s].weight;
  stats.uncovered = canvas.resolve(weights, out);
  if (options.fill && stats.uncovered > 0) {
    stats.fill = fill_holes(out, canvas.coverage(), canvas.labels(), scratch.fill);
  }
  return stats;
}

}  // namespace mm::dec
