// Encodes one arc: two keyframes and the cameras of the frames between them
// become one block list (both sources, back to front) and a t per frame.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "mm/bitstream/node_geometry.h"
#include "mm/bitstream/syntax.h"
#include "mm/encoder/source.h"

namespace mm::enc {

struct ArcSettings {
  double threshold_px = 1.0;  // quadtree: largest displacement spread inside a block
  // > 0: the quadtree by rate and distortion instead, at this exchange rate
  // (squared error per bit), keeping no block whole whose spread exceeds
  // rd_max_spread_px; threshold_px is then not used.
  double rd_lambda = 0;
  double rd_max_spread_px = 4.0;
  int max_block_log2 = 5;  // 32 x 32 roots
  // A quadratic term is added to a block only where the linear trajectory
  // misses the exact positions by more than this.
  double quadratic_tolerance_px = 0.25;
  bool allow_quadratic = true;
  // Check the drawing order against a Z-buffer in every in-between camera.
  bool check_priority = true;
  // 0: polynomial trajectories in t (the paper); 1: projective (exact
  // reprojection of each block's anchor, the rotation removed exactly);
  // -1: whichever places the blocks closer to their exact positions.
  int motion_model = 0;
};

struct ArcStats {
  std::size_t blocks[2] = {0, 0};  // per source
  std::size_t quadratic_blocks = 0;
  std::size_t pixels = 0;  // source pixels covered by blocks, both sources
  double blocks_per_pixel() const { return pixels ? double(blocks[0] + blocks[1]) / double(pixels) : 0.0; }
  // Largest distance between a block's fitted trajectory and its mean exact
  // displacement over the in-between frames (before quantisation), px.
  double max_fit_error_px = 0;
  bool still = false;  // every camera equal: no blocks at all
  int motion_model = 0;
  // Mean over blocks of the largest distance (px) between where each model
  // puts a block and its exact mean displacement, over the in-between frames.
  double model_error_px[2] = {0, 0};
  // Pixels, summed over the in-between frames, where the order shows another
  // surface than a Z-buffer in that frame's camera would (see priority.h).
  std::size_t priority_violations = 0;
};

struct ArcEncoding {
  bs::Face face;
  std::vector<std::uint32_t> t;  // per in-between frame, in 1/65536
  // motion_model 1: per in-between frame, each source's projective params.
  std::vector<std::vector<bs::ProjectiveParams>> projective;
  // Planar faces: per in-between frame, the steps its params are coded with
  // (spec.md 4.10); `projective` holds what a decoder reads back. Empty: raw.
  std::vector<std::array<std::uint8_t, 3>> param_shifts;
  ArcStats stats;
};

ArcEncoding encode_arc(const SourceView& a, const SourceView& b, const std::vector<Camera>& inbetween,
                       const ArcSettings& settings);

// The same arc on bitstream 2.0's geometry: each keyframe's planar blocks
// (judged in the other keyframe's camera and the middle in-between's, to
// settings.threshold_px, largest block 1 << geometry_max_block_log2) drawn
// by a motion_model 2 face with every in-between's exact params. The face's
// blocks are both geometries as a decoder reads them (source 0, then 1);
// `geometry`, if given, receives the two GEOMs. t as encode_arc gives it.
ArcEncoding encode_planar_arc(const SourceView& a, const SourceView& b, const std::vector<Camera>& inbetween,
                              const ArcSettings& settings, int geometry_max_block_log2 = 7,
                              std::vector<bs::NodeGeometry>* geometry = nullptr);

}  // namespace mm::enc
