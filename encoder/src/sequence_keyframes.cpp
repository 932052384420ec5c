#include "sequence_keyframes.h"

#include <algorithm>

#include "hole_patch_encoder.h"
#include "keyframe_chain.h"
#include "mm/analysis/metrics.h"
#include "mm/bitstream/alpha_mask.h"
#include "mm/bitstream/predicted_keyframe.h"

namespace mm::enc {
namespace {

// A sprite keyframe's pixels outside the object are not shown, but bilinear
// drawing reads them next to the object's edge: they get the colour of the
// nearest object pixels (averaged, a ring per pass), so edges keep their
// colour and the flat rest codes to almost nothing.
void extend_object_colour(RgbImage& color, const std::vector<std::uint8_t>& mask, int passes = 4) {
  const int w = color.width, h = color.height;
  std::vector<std::uint8_t> known = mask, next = mask;
  for (int pass = 0; pass < passes; ++pass) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
        if (known[i]) continue;
        int sum[3] = {0, 0, 0}, n = 0;
        const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
          if (!known[std::size_t(ny[k]) * std::size_t(w) + std::size_t(nx[k])]) continue;
          for (int c = 0; c < 3; ++c) sum[c] += color.at(nx[k], ny[k])[c];
          ++n;
        }
        if (n == 0) continue;
        for (int c = 0; c < 3; ++c) color.at(x, y)[c] = std::uint8_t((sum[c] + n / 2) / n);
        next[i] = 1;
      }
    known = next;
  }
}

}  // namespace

double keyframe_lambda(const FrameSource& source, const KeyframeSettings& settings, double measured) {
  if (measured > 0 || settings.lossless) return measured;
  RgbImage first;
  DepthImage depth;
  source.load(0, first, depth);
  return measure_hole_patch_price(first, settings, 1.0).lambda;
}

std::vector<EncodedKeyframe> code_keyframes(const FrameSource& source, const KeyframePlan& plan,
                                            const std::vector<bs::NodeGeometry>& geometry,
                                            const KeyframeSettings& settings,
                                            const SequenceSettings& sequence, double lambda,
                                            SequenceStats& stats, std::vector<double>& frame_sse,
                                            const std::function<void(std::size_t)>& done) {
  const std::vector<std::size_t>& keys = plan.keys;
  std::vector<EncodedKeyframe> coded;
  coded.reserve(keys.size());
  stats.predicted_keyframes = 0;
  stats.bytes_intra_equivalent = 0;
  RgbImage previous;  // keyframe k - 1 as decoded
  int depth = 0;      // predicted keyframes since the last intra one
  // A chain may hold no more predicted keyframes than spec.md 5.6.3 allows.
  const int chain_limit = bs::kMaxPredictionDepth + 1;
  core::SynthesisScratch scratch;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    RgbImage color;
    DepthImage depth_image;
    source.load(keys[k], color, depth_image);
    std::vector<std::uint8_t> mask;
    if (sequence.alpha) {
      mask.resize(depth_image.values.size());
      for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = !is_transparent(depth_image.values[i]);
      extend_object_colour(color, mask);
    }
    KeyframeCandidate candidate;
    candidate.truth = &color;
    // The params of a planar arc's endpoint take node k - 1 to node k's camera.
    if (k > 0 && k - 1 < geometry.size() && depth + 1 < std::min(sequence.intra_every, chain_limit) &&
        plan.arcs[k - 1].face.motion_model == bs::kMotionModelPlanar) {
      candidate.reference = &previous;
      candidate.reference_node = std::uint32_t(k - 1);
      candidate.reference_geometry = &geometry[k - 1];
      candidate.reference_params = plan.arcs[k - 1].face.endpoints[0][1];
    }
    KeyframeChoice choice = choose_keyframe_coding(candidate, settings, lambda, scratch);
    frame_sse[keys[k]] = analysis::squared_error(choice.decoded, color);
    depth = choice.predicted ? depth + 1 : 0;
    stats.predicted_keyframes += choice.predicted;
    stats.bytes_intra_equivalent += choice.intra_bytes;
    coded.push_back(std::move(choice.coded));
    previous = std::move(choice.decoded);
    if (sequence.alpha) coded.back().alpha = bs::encode_alpha_mask(mask, color.width, color.height);
    if (done) done(k);
  }
  return coded;
}

}  // namespace mm::enc
