#include "mm/core/frame_params.h"

#include <algorithm>

#include "mm/bitstream/fixed_point.h"

namespace mm::core {

FrameParams arc_params(std::uint32_t t) {
  FrameParams f;
  const std::uint32_t w1 = std::clamp<std::uint32_t>((t + 128) >> 8, 1, bs::kWeightOne - 1);
  f.sources[0].s = t;
  f.sources[0].weight = bs::kWeightOne - w1;
  f.sources[1].s = bs::kTOne - t;
  f.sources[1].weight = w1;
  return f;
}

FrameParams face_params(const bs::Face& face, std::uint32_t t, const std::vector<bs::ProjectiveParams>* exact,
                        std::uint32_t t2) {
  FrameParams f = arc_params(t);
  if (face.source_count == 3) {
    // Barycentric weights in 1/256, each at least 1, summing to 256.
    const std::uint32_t w1 = std::clamp<std::uint32_t>((t + 128) >> 8, 1, 254);
    const std::uint32_t w2 = std::clamp<std::uint32_t>((t2 + 128) >> 8, 1, 255 - w1);
    f.sources[0].weight = 256 - w1 - w2;
    f.sources[1].weight = w1;
    f.sources[2].weight = w2;
  }
  if (!bs::uses_projective_params(face.motion_model)) return f;
  for (int s = 0; s < face.source_count && s < 3; ++s) {
    const auto& e = face.endpoints[std::size_t(s)];
    if (exact && std::size_t(s) < exact->size())
      f.sources[s].projective = (*exact)[std::size_t(s)];
    else
      f.sources[s].projective = bs::blend_projective(e[0], e[1], e[2], t, face.source_count == 3 ? t2 : 0);
  }
  return f;
}

}  // namespace mm::core
