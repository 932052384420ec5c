// A face's blocks sorted into bands of rows by where they land, so a frame
// can be drawn one band at a time: the band's layers, and the source rows its
// blocks read, stay in cache, and bands can be drawn by different threads.
// Within a band the blocks keep their list order, and each pixel belongs to
// exactly one band, so every pixel ends up with the same block as drawing
// the whole list in order (spec.md 5.3).
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "mm/core/block_mover.h"
#include "mm/core/worker_pool.h"

namespace mm::core {

class BlockBins {
 public:
  // Places every drawable block of `face` on the canvas's frame and sorts
  // them into bands, with the pool's threads; the result does not depend on
  // their number. Keeps its memory between frames.
  void build(const bs::Face& face, std::span<const RgbImage* const> sources, const FrameParams& params,
             Resampling resampling, const Canvas& canvas, WorkerPool& pool);

  int bands() const { return bands_; }
  int band_top(int band) const { return band * kBandHeight; }
  int band_bottom(int band) const { return std::min((band + 1) * kBandHeight, height_); }

  // Draws the rows of band `band` of every block in it, in list order.
  void draw_band(int band, std::span<const RgbImage* const> sources, Canvas& canvas) const;

 private:
  // Rows per band: two 1080p layers of 16 rows take about 370 KB, which
  // stays in a core's L2 cache with the source rows they read.
  static constexpr int kBandHeight = 16;

  int height_ = 0, bands_ = 0;
  struct Chunk {
    std::vector<PlacedBlock> placed;   // a consecutive part of the list, placed
    std::vector<std::uint32_t> count;  // per band: its members, then where the next goes
  };
  std::vector<Chunk> chunks_;
  std::vector<std::uint32_t> band_start_;  // bands_ + 1 offsets into members_
  // Copies of the placed blocks, by band, in list order: a band reads its
  // blocks in sequence rather than gathering them from all over the list.
  std::vector<PlacedBlock> members_;
};

}  // namespace mm::core
