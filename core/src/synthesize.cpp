#include "mm/core/synthesize.h"

#include <algorithm>

namespace mm::core {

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
  canvas.size(sources[0]->width, sources[0]->height, layers);
  WorkerPool& pool = scratch.pool;
  pool.resize(options.threads);
  std::uint32_t weights[kMaxSources];
  for (int s = 0; s < kMaxSources; ++s) weights[s] = params.sources[s].weight;
  canvas.prepare_output(out);
  // The frame in bands of rows, each drawn and merged while it is in cache,
  // by any thread: bands write disjoint rows.
  BlockBins& bins = scratch.bins;
  bins.build(face, sources, params, options.resampling, canvas, pool);
  std::vector<std::size_t>& uncovered = scratch.uncovered_per_band;
  uncovered.assign(std::size_t(bins.bands()), 0);
  pool.run(std::size_t(bins.bands()), [&](std::size_t k) {
    const int band = int(k);
    canvas.clear_rows(bins.band_top(band), bins.band_bottom(band));
    bins.draw_band(band, sources.first(std::size_t(layers)), canvas);
    uncovered[k] = canvas.resolve_rows(weights, out, bins.band_top(band), bins.band_bottom(band));
  });
  stats.uncovered = 0;
  for (std::size_t u : uncovered) stats.uncovered += u;
  if (options.fill && stats.uncovered > 0) {
    stats.fill = fill_holes(out, canvas.coverage(), canvas.labels(), scratch.fill);
  }
  return stats;
}

}  // namespace mm::core
