// Keyframes as the decoder will have them, and the choice of coding each
// intra or against its prediction (spec.md 5.6.3, 11.2): the previous node's
// keyframe, as decoded, drawn to this node's camera through its geometry.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <vector>

#include "mm/bitstream/node_geometry.h"
#include "mm/common/image.h"
#include "mm/core/synthesize.h"
#include "mm/encoder/keyframe_encoder.h"

namespace mm::enc {

// Decodes node k of a coded plan, following predicted keyframes' references
// (closed loop: what every decoder reconstructs). Keeps the last few.
class DecodedKeyframes {
 public:
  DecodedKeyframes(const std::vector<EncodedKeyframe>& coded, const std::vector<bs::NodeGeometry>& geometry,
                   int width, int height)
      : coded_(&coded), geometry_(&geometry), width_(width), height_(height) {}
  // Throws std::runtime_error when a keyframe does not decode.
  const RgbImage& get(std::size_t k);

 private:
  const std::vector<EncodedKeyframe>* coded_;
  const std::vector<bs::NodeGeometry>* geometry_;
  int width_, height_;
  std::map<std::size_t, RgbImage> kept_;
  core::SynthesisScratch scratch_;
};

// One keyframe to code: its image, and when it may be predicted, the
// decoded previous keyframe with that node's geometry and the params from
// it to this camera.
struct KeyframeCandidate {
  const RgbImage* truth = nullptr;
  const RgbImage* reference = nullptr;  // null: intra only
  std::uint32_t reference_node = 0;
  const bs::NodeGeometry* reference_geometry = nullptr;
  bs::ProjectiveParams reference_params;
};

struct KeyframeChoice {
  EncodedKeyframe coded;
  RgbImage decoded;
  bool predicted = false;
  std::size_t intra_bytes = 0;  // what the intra picture would have cost
};

// Codes the keyframe intra and, with a reference, as a residual against its
// prediction; keeps whichever costs less squared error plus `lambda` times
// its bits (lossless: the fewer bytes; both exact).
KeyframeChoice choose_keyframe_coding(const KeyframeCandidate& candidate, const KeyframeSettings& settings,
                                      double lambda, core::SynthesisScratch& scratch);

}  // namespace mm::enc
