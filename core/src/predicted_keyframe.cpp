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

namespace {

inline std::uint8_t add_sample(std::uint8_t p, std::uint8_t d, std::uint8_t residual_codec) {
  return residual_codec == kKeyframeLossless ? std::uint8_t(p + d)
                                             : std::uint8_t(std::clamp(int(p) + int(d) - 128, 0, 255));
}

}  // namespace

bool add_frame_residual(const bs::FrameResidual& r, RgbImage& frame, RgbImage& residual, std::string& error,
                        int threads) {
  std::string why;
  if (!decode_keyframe(r.residual_codec, r.payload.data(), r.payload.size(), int(r.width), int(r.height),
                       residual, why, threads))
    return error = "residual: " + why, false;
  for (std::uint32_t j = 0; j < r.height; ++j) {
    std::uint8_t* out = frame.at(int(r.x), int(r.y + j));
    const std::uint8_t* d = residual.at(0, int(j));
    for (std::uint32_t i = 0; i < 3 * r.width; ++i) out[i] = add_sample(out[i], d[i], r.residual_codec);
  }
  return true;
}

bool add_frame_residual(const bs::FrameResidual& r, RgbImage& frame, std::string& error, int threads) {
  RgbImage residual;
  return add_frame_residual(r, frame, residual, error, threads);
}

bool add_keyframe_residual(const RgbImage& prediction, std::uint8_t residual_codec, const std::uint8_t* data,
                           std::size_t size, RgbImage& out, RgbImage& residual, std::string& error,
                           int threads) {
  std::string why;
  if (!decode_keyframe(residual_codec, data, size, prediction.width, prediction.height, residual, why,
                       threads))
    return error = "residual: " + why, false;
  RgbImage sum(prediction.width, prediction.height);
  const std::uint8_t* p = prediction.pixels.data();
  const std::uint8_t* d = residual.pixels.data();
  for (std::size_t i = 0; i < sum.pixels.size(); ++i) sum.pixels[i] = add_sample(p[i], d[i], residual_codec);
  out = std::move(sum);
  return true;
}

bool add_keyframe_residual(const RgbImage& prediction, std::uint8_t residual_codec, const std::uint8_t* data,
                           std::size_t size, RgbImage& out, std::string& error, int threads) {
  RgbImage residual;
  return add_keyframe_residual(prediction, residual_codec, data, size, out, residual, error, threads);
}

}  // namespace mm::core
