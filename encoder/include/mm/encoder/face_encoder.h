// Encodes a face between any 2 or 3 source keyframes with the projective
// motion model: the general case behind 2D lattices (virtual holograms),
// where a view is a barycentric mix of three nodes.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "mm/bitstream/syntax.h"
#include "mm/encoder/arc_encoder.h"
#include "mm/encoder/source.h"

namespace mm::enc {

struct FaceTarget {
  Camera camera;
  std::uint32_t t = 0, t2 = 0;  // weights of sources 1 and 2, 1/65536
};

struct FaceEncoding {
  bs::Face face;
  std::vector<std::vector<bs::ProjectiveParams>> projective;  // per target, per source
  ArcStats stats;
};

// Throws std::invalid_argument for fewer than 2 or more than 3 sources, and
// std::runtime_error if the cameras need params beyond the syntax's bounds.
FaceEncoding encode_projective_face(std::span<const SourceView> sources,
                                    const std::vector<FaceTarget>& targets, const ArcSettings& settings);

}  // namespace mm::enc
