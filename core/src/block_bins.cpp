#include "mm/core/block_bins.h"

#include <algorithm>

namespace mm::core {

void BlockBins::build(const bs::Face& face, std::span<const RgbImage* const> sources,
                      const FrameParams& params, Resampling resampling, const Canvas& canvas,
                      WorkerPool& pool) {
  height_ = canvas.height();
  bands_ = (height_ + kBandHeight - 1) / kBandHeight;
  const std::size_t bands = std::size_t(bands_);
  // The list in consecutive chunks, one per thread: each places its blocks
  // and counts them per band; a band's members are then laid out chunk by
  // chunk, which is list order.
  const std::size_t chunks = std::size_t(pool.threads());
  chunks_.resize(chunks);
  const std::size_t total = face.blocks.size();
  pool.run(chunks, [&](std::size_t c) {
    Chunk& chunk = chunks_[c];
    chunk.placed.clear();
    chunk.count.assign(bands, 0);
    const std::size_t first = total * c / chunks, last = total * (c + 1) / chunks;
    for (std::size_t k = first; k < last; ++k) {
      const bs::Block& b = face.blocks[k];
      if (b.source >= sources.size() || b.source >= canvas.sources()) continue;
      PlacedBlock p;
      if (!place_block(b, *sources[b.source], face.motion_model, params.sources[b.source], resampling,
                       canvas.width(), canvas.height(), p))
        continue;
      chunk.placed.push_back(p);
      for (int band = p.y0 / kBandHeight; band <= (p.y1 - 1) / kBandHeight; ++band) ++chunk.count[band];
    }
  });
  band_start_.assign(bands + 1, 0);
  std::uint32_t at = 0;
  for (std::size_t band = 0; band < bands; ++band) {
    band_start_[band] = at;
    for (Chunk& chunk : chunks_) {
      const std::uint32_t n = chunk.count[band];
      chunk.count[band] = at;  // from here on: where the chunk's next member of the band goes
      at += n;
    }
  }
  band_start_[bands] = at;
  members_.resize(at);
  pool.run(chunks, [&](std::size_t c) {
    Chunk& chunk = chunks_[c];
    for (const PlacedBlock& p : chunk.placed)
      for (int band = p.y0 / kBandHeight; band <= (p.y1 - 1) / kBandHeight; ++band)
        members_[chunk.count[band]++] = p;
  });
}

namespace {

// Asks for the source rows a placed block will read in rows [y_lo, y_hi), a
// few blocks ahead of drawing it. Blocks come in priority order, not by
// position, so each reads rows the hardware prefetcher cannot predict; with
// the requests in flight together, the misses overlap instead of queueing.
void prefetch_source(const PlacedBlock& p, int y_lo, int y_hi, const RgbImage& src) {
  if (p.warped) return;  // its source rows are not the destination's shifted
  const std::size_t row_bytes = 3 * std::size_t(p.x1 - p.x0);
  for (int y = y_lo; y < y_hi; ++y) {
    const std::uint8_t* row = src.at(p.x0 - p.dx, y - p.dy);
    __builtin_prefetch(row);
    __builtin_prefetch(row + row_bytes - 1);
  }
}

}  // namespace

void BlockBins::draw_band(int band, std::span<const RgbImage* const> sources, Canvas& canvas) const {
  LayerPointers layers[kMaxSources];
  for (int s = 0; s < canvas.sources(); ++s) layers[s] = canvas.pointers(s);
  const int top = band_top(band), bottom = band_bottom(band);
  constexpr std::uint32_t kAhead = 8;
  const std::uint32_t begin = band_start_[band], end = band_start_[band + 1];
  for (std::uint32_t m = begin; m < std::min(begin + kAhead, end); ++m) {
    const PlacedBlock& p = members_[m];
    prefetch_source(p, std::max(p.y0, top), std::min(p.y1, bottom), *sources[p.source]);
  }
  for (std::uint32_t m = begin; m < end; ++m) {
    if (m + kAhead < end) {
      const PlacedBlock& ahead = members_[m + kAhead];
      prefetch_source(ahead, std::max(ahead.y0, top), std::min(ahead.y1, bottom), *sources[ahead.source]);
    }
    const PlacedBlock& p = members_[m];
    draw_placed(p, std::max(p.y0, top), std::min(p.y1, bottom), *sources[p.source], layers[p.source]);
  }
}

}  // namespace mm::core
