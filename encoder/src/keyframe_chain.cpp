#include "keyframe_chain.h"

#include <stdexcept>
#include <string>

#include "mm/analysis/metrics.h"
#include "mm/bitstream/predicted_keyframe.h"
#include "mm/core/keyframe_decoder.h"
#include "mm/core/predicted_keyframe.h"

namespace mm::enc {
namespace {

constexpr std::size_t kKept = 3;

RgbImage decode_intra(const EncodedKeyframe& k, int width, int height) {
  RgbImage out;
  std::string error;
  if (!core::decode_keyframe(k.codec, k.payload.data(), k.payload.size(), width, height, out, error))
    throw std::runtime_error("keyframe does not decode: " + error);
  return out;
}

}  // namespace

const RgbImage& DecodedKeyframes::get(std::size_t k) {
  if (auto it = kept_.find(k); it != kept_.end()) return it->second;
  const EncodedKeyframe& c = (*coded_)[k];
  RgbImage image;
  if (c.codec == bs::kKeyframePredicted) {
    bs::PredictedKeyframe p;
    std::string error;
    if (!bs::read_predicted_keyframe(c.payload.data(), c.payload.size(), p, error))
      throw std::runtime_error("keyframe " + std::to_string(k) + ": " + error);
    // A copy: fetching the reference may evict other kept pictures.
    const RgbImage reference = get(p.ref_node_id);
    RgbImage prediction;
    core::predict_keyframe(reference, (*geometry_)[p.ref_node_id], p.ref_params, scratch_, prediction);
    if (!core::add_keyframe_residual(prediction, p.residual_codec, p.residual, p.residual_size, image, error))
      throw std::runtime_error("keyframe " + std::to_string(k) + ": " + error);
  } else {
    image = decode_intra(c, width_, height_);
  }
  if (kept_.size() >= kKept) kept_.erase(kept_.begin());
  return kept_[k] = std::move(image);
}

KeyframeChoice choose_keyframe_coding(const KeyframeCandidate& candidate, const KeyframeSettings& settings,
                                      double lambda, core::SynthesisScratch& scratch) {
  const RgbImage& truth = *candidate.truth;
  KeyframeChoice intra;
  intra.coded = encode_keyframe(truth, settings);
  intra.decoded = decode_intra(intra.coded, truth.width, truth.height);
  intra.intra_bytes = intra.coded.payload.size();
  if (!candidate.reference) return intra;

  RgbImage prediction;
  core::predict_keyframe(*candidate.reference, *candidate.reference_geometry, candidate.reference_params,
                         scratch, prediction);
  const std::uint8_t residual_codec = settings.lossless ? core::kKeyframeLossless : core::kKeyframeAv1;
  const EncodedKeyframe residual =
      encode_keyframe(core::keyframe_residual(truth, prediction, residual_codec), settings);
  KeyframeChoice predicted;
  predicted.predicted = true;
  predicted.intra_bytes = intra.intra_bytes;
  predicted.coded.codec = bs::kKeyframePredicted;
  predicted.coded.payload = bs::write_predicted_keyframe(candidate.reference_node, candidate.reference_params,
                                                         residual_codec, residual.payload);
  std::string error;
  if (!core::add_keyframe_residual(prediction, residual_codec, residual.payload.data(),
                                   residual.payload.size(), predicted.decoded, error))
    throw std::runtime_error("predicted keyframe does not decode: " + error);
  const auto cost = [&](const KeyframeChoice& c) {
    const double bits = 8.0 * double(c.coded.payload.size());
    return settings.lossless ? bits : analysis::squared_error(c.decoded, truth) + lambda * bits;
  };
  return cost(predicted) < cost(intra) ? std::move(predicted) : std::move(intra);
}

}  // namespace mm::enc
