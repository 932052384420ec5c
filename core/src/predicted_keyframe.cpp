#include "mm/core/predicted_keyframe.h"

#include <algorithm>

#include "mm/bitstream/syntax.h"
#include "mm/core/keyframe_decoder.h"

namespace mm::core {

void predict_keyframe(const RgbImage& reference, const bs::NodeGeometry& geometry,
                      const bs::ProjectiveParams& ref_params, SynthesisScratch& scratch, RgbImage& out,
                      int threads) {
  // The planar face of spec.md 5.6.3 that exists only in decoding: one
  // source, its geometry's blocks, the whole weight.
  bs::Face face;
  face.motion_model = bs::kMotionModelPlanar;
  face.source_count = 1;
  face.resampling = 1;
  face.max_block_log2 = 0;
  face.blocks = geometry.blocks;
  for (bs::Block& b : face.blocks) b.source = 0;
  FrameParams params;
  params.sources[0].weight = bs::kWeightOne;
  params.sources[0].projective = ref_params;
  SynthesisOptions options;
  options.resampling = Resampling::bilinear;
  options.fill = true;
  options.threads = threads;
  const RgbImage* sources[1] = {&reference};
  synthesize(face, sources, params, options, scratch, out);
}

RgbImage keyframe_residual(const RgbImage& truth, const RgbImage& prediction, std::uint8_t residual_codec) {
  RgbImage r(truth.width, truth.height);
  for (std::size_t i = 0; i < r.pixels.size(); ++i) {
    const int d = int(truth.pixels[i]) - int(prediction.pixels[i]);
    r.pixels[i] = residual_codec == kKeyframeLossless ? std::uint8_t(d & 255)
                                                      : std::uint8_t(std::clamp(d + 128, 0, 255));
  }
  return r;
}

bool add_keyframe_residual(const RgbImage& prediction, std::uint8_t residual_codec, const std::uint8_t* data,
                           std::size_t size, RgbImage& out, std::string& error, int threads) {
  RgbImage residual;
  std::string why;
  if (!decode_keyframe(residual_codec, data, size, prediction.width, prediction.height, residual, why,
                       threads))
    return error = "residual: " + why, false;
  RgbImage sum(prediction.width, prediction.height);
  const std::uint8_t* p = prediction.pixels.data();
  const std::uint8_t* d = residual.pixels.data();
  if (residual_codec == kKeyframeLossless) {
    for (std::size_t i = 0; i < sum.pixels.size(); ++i) sum.pixels[i] = std::uint8_t(p[i] + d[i]);
  } else {
    for (std::size_t i = 0; i < sum.pixels.size(); ++i)
      sum.pixels[i] = std::uint8_t(std::clamp(int(p[i]) + int(d[i]) - 128, 0, 255));
  }
  out = std::move(sum);
  return true;
}

}  // namespace mm::core
