#include "frame_residual_encoder.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "mm/analysis/metrics.h"
#include "mm/core/keyframe_decoder.h"
#include "mm/core/predicted_keyframe.h"

namespace mm::enc {
namespace {

// Qualities tried: the keyframes' and two coarser steps, since a residual
// over a good prediction pays best at a lower quality than the keyframes.
constexpr int kQualitySteps[] = {0, 15, 30};

}  // namespace

std::optional<bs::FrameResidual> choose_frame_residual(std::uint32_t frame_index, const RgbImage& decoded,
                                                       const RgbImage& truth,
                                                       const KeyframeSettings& settings, double lambda,
                                                       FrameResidualDecision& decision) {
  decision = FrameResidualDecision{};
  decision.sse_before = decision.sse_after = analysis::squared_error(decoded, truth);
  if (settings.lossless || decision.sse_before == 0) return std::nullopt;
  const RgbImage residual_image = core::keyframe_residual(truth, decoded, core::kKeyframeAv1);
  std::optional<bs::FrameResidual> best;
  double best_cost = decision.sse_before;
  for (int step : kQualitySteps) {
    KeyframeSettings ks = settings;
    ks.quality = std::max(0, settings.quality - step);
    if (step > 0 && ks.quality == settings.quality) break;
    const EncodedKeyframe coded = encode_keyframe(residual_image, ks);
    bs::FrameResidual r;
    r.frame_index = frame_index;
    r.width = std::uint32_t(truth.width);
    r.height = std::uint32_t(truth.height);
    r.residual_codec = core::kKeyframeAv1;
    r.payload = coded.payload;
    RgbImage corrected = decoded;
    std::string error;
    if (!core::add_frame_residual(r, corrected, error))
      throw std::runtime_error("frame " + std::to_string(frame_index) +
                               ": residual does not decode: " + error);
    const double after = analysis::squared_error(corrected, truth);
    const double bytes = double(bs::kResidualHeaderSize + 12 + r.payload.size());  // the whole chunk
    const double cost = after + lambda * 8.0 * bytes;
    if (cost < best_cost) {
      best_cost = cost;
      decision.sse_after = after;
      decision.bytes = r.payload.size();
      decision.quality = ks.quality;
      best = std::move(r);
    }
  }
  return best;
}

}  // namespace mm::enc
