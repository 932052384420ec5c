// Reference renderers for tests and benchmarks, not part of the codec (they
// use the encoder's pixel tracking and the core's canvas): exact
// per-pixel reprojection, and the paper's basic method (per-pixel morph maps,
// linear in t, drawn with a Z-buffer). Both blend and fill holes exactly as
// the decoder does, so differences come from the motion alone.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "mm/common/image.h"
#include "mm/encoder/source.h"

namespace mm::analysis {

struct ReferenceResult {
  RgbImage image;
  std::size_t uncovered = 0;  // before the fill
  std::vector<std::uint8_t> coverage_before_fill;
};

// Every pixel of A and B projected exactly into `target`; t (1/65536) sets
// the blend weights as for a decoded frame.
ReferenceResult exact_reprojection(const enc::SourceView& a, const enc::SourceView& b, const Camera& target,
                                   std::uint32_t t, bool use_b = true);

// Per-pixel morph map from one keyframe to the other, with each pixel's
// disparity label in the arc's common frame.
struct MorphMap {
  int width = 0, height = 0;
  std::vector<glm::vec2> offset;
  std::vector<std::uint16_t> label;
};

// The maps A->B and B->A, labelled consistently.
void morph_maps(const enc::SourceView& a, const enc::SourceView& b, MorphMap& a_to_b, MorphMap& b_to_a);

// The paper's basic method at t: pixel p of A moves by t * offset, of B by
// (1 - t) * offset; a Z-buffer on the labels resolves visibility.
ReferenceResult zbuffer_warp(const RgbImage& a, const MorphMap& a_to_b, const RgbImage& b,
                             const MorphMap& b_to_a, std::uint32_t t);

}  // namespace mm::analysis
