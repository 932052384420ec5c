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
  WorkerPool& pool = scratch.pool;
  pool.resize(options.threads);
  // One layer per part; then the merge in bands of rows. Both are split so
  // that no two parts write the same bytes.
  pool.run(std::size_t(layers),
           [&](std::size_t s) { move_blocks(face, sources, params, options.resampling, canvas, int(s)); });
  std::uint32_t weights[kMaxSources];
  for (int s = 0; s < kMaxSources; ++s) weights[s] = params.sources[s].weight;
  canvas.prepare_output(out);
  constexpr int kMaxBands = 64;
  const int bands = std::min(pool.threads(), kMaxBands), height = canvas.height();
  std::size_t uncovered[kMaxBands] = {};
  pool.run(std::size_t(bands), [&](std::size_t k) {
    const int y0 = int(std::int64_t(height) * std::int64_t(k) / bands);
    const int y1 = int(std::int64_t(height) * std::int64_t(k + 1) / bands);
    uncovered[k] = canvas.resolve_rows(weights, out, y0, y1);
  });
  stats.uncovered = 0;
  for (std::size_t u : uncovered) stats.uncovered += u;
  if (options.fill && stats.uncovered > 0) {
    stats.fill = fill_holes(out, canvas.coverage(), canvas.labels(), scratch.fill);
  }
  return stats;
}

}  // namespace mm::dec
