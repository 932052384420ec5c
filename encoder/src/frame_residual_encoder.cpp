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

struct Rect {
  int x = 0, y = 0, width = 0, height = 0;
};

RgbImage crop(const RgbImage& image, const Rect& r) {
  RgbImage out(r.width, r.height);
  for (int j = 0; j < r.height; ++j)
    std::copy_n(image.at(r.x, r.y + j), 3 * std::size_t(r.width), out.at(0, j));
  return out;
}

// The best residual so far, by squared error plus lambda times its bits.
struct Choice {
  std::optional<bs::FrameResidual> residual;
  double cost = 0;
};

// Codes `residual_image` (the residual of rectangle `r`, for `codec`) with
// `ks`, and keeps it in `best` if it costs less there.
void try_residual(std::uint32_t frame_index, const RgbImage& decoded, const RgbImage& truth, const Rect& r,
                  const RgbImage& residual_image, std::uint8_t codec, const KeyframeSettings& ks,
                  double lambda, Choice& best, FrameResidualDecision& decision) {
  const EncodedKeyframe coded = encode_keyframe(residual_image, ks);
  bs::FrameResidual candidate;
  candidate.frame_index = frame_index;
  candidate.x = std::uint32_t(r.x);
  candidate.y = std::uint32_t(r.y);
  candidate.width = std::uint32_t(r.width);
  candidate.height = std::uint32_t(r.height);
  candidate.residual_codec = codec;
  candidate.payload = coded.payload;
  RgbImage corrected = decoded;
  std::string error;
  if (!core::add_frame_residual(candidate, corrected, error))
    throw std::runtime_error("frame " + std::to_string(frame_index) + ": residual does not decode: " + error);
  const double after = analysis::squared_error(corrected, truth);
  const double bytes = double(bs::kResidualHeaderSize + 12 + candidate.payload.size());  // the whole chunk
  const double cost = after + lambda * 8.0 * bytes;
  if (best.residual && cost >= best.cost) return;
  best.cost = cost;
  decision.sse_after = after;
  decision.bytes = candidate.payload.size();
  decision.quality = ks.lossless ? -2 : ks.quality;
  best.residual = std::move(candidate);
}

// AV1 residuals of rectangle `r` at the keyframes' quality and coarser.
void try_lossy(std::uint32_t frame_index, const RgbImage& decoded, const RgbImage& truth, const Rect& r,
               const KeyframeSettings& settings, double lambda, Choice& best,
               FrameResidualDecision& decision) {
  const RgbImage residual_image =
      core::keyframe_residual(crop(truth, r), crop(decoded, r), core::kKeyframeAv1);
  for (int step : kQualitySteps) {
    KeyframeSettings ks = settings;
    ks.quality = std::max(0, settings.quality - step);
    if (step > 0 && ks.quality == settings.quality) break;
    try_residual(frame_index, decoded, truth, r, residual_image, core::kKeyframeAv1, ks, lambda, best,
                 decision);
  }
}

// The smallest rectangle holding every nonzero pixel of `mask`; empty when
// there is none.
Rect bounding_rect(const std::vector<std::uint8_t>& mask, int width, int height) {
  int x0 = width, y0 = height, x1 = -1, y1 = -1;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      if (mask[std::size_t(y) * std::size_t(width) + std::size_t(x)]) {
        x0 = std::min(x0, x), x1 = std::max(x1, x);
        y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
  return x1 < 0 ? Rect{} : Rect{x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

// The best residual, or none when sending nothing costs less.
std::optional<bs::FrameResidual> keep_if_cheaper(Choice& best, FrameResidualDecision& decision) {
  if (best.residual && best.cost < decision.sse_before) return std::move(best.residual);
  decision.sse_after = decision.sse_before;
  decision.bytes = 0;
  decision.quality = -1;
  return std::nullopt;
}

}  // namespace

std::optional<bs::FrameResidual> choose_frame_residual(std::uint32_t frame_index, const RgbImage& decoded,
                                                       const RgbImage& truth,
                                                       const KeyframeSettings& settings, double lambda,
                                                       FrameResidualDecision& decision) {
  decision = FrameResidualDecision{};
  decision.sse_before = decision.sse_after = analysis::squared_error(decoded, truth);
  if (settings.lossless || decision.sse_before == 0) return std::nullopt;
  Choice best;
  try_lossy(frame_index, decoded, truth, Rect{0, 0, truth.width, truth.height}, settings, lambda, best,
            decision);
  return keep_if_cheaper(best, decision);
}

std::optional<bs::FrameResidual> choose_sent_pixels(std::uint32_t frame_index, const RgbImage& decoded,
                                                    const RgbImage& sent,
                                                    const std::vector<std::uint8_t>& mask,
                                                    const KeyframeSettings& settings, double lambda,
                                                    bool exact, FrameResidualDecision& decision) {
  decision = FrameResidualDecision{};
  const Rect r = bounding_rect(mask, decoded.width, decoded.height);
  if (r.width == 0) return std::nullopt;
  // What is known of the frame: the sent pixels; elsewhere the synthesis is
  // the best guess, so a residual should leave it alone.
  RgbImage target = decoded;
  for (std::size_t p = 0; p < mask.size(); ++p)
    if (mask[p]) std::copy_n(&sent.pixels[3 * p], 3, &target.pixels[3 * p]);
  decision.sse_before = decision.sse_after = analysis::squared_error(decoded, target);
  if (decision.sse_before == 0) return std::nullopt;
  // Without loss: codec 0 on the rectangle, which is exact whatever lambda.
  Choice best;
  KeyframeSettings lossless = settings;
  lossless.lossless = true;
  try_residual(frame_index, decoded, target, r,
               core::keyframe_residual(crop(target, r), crop(decoded, r), core::kKeyframeLossless),
               core::kKeyframeLossless, lossless, lambda, best, decision);
  if (exact || settings.lossless) return std::move(best.residual);
  try_lossy(frame_index, decoded, target, r, settings, lambda, best, decision);
  return keep_if_cheaper(best, decision);
}

}  // namespace mm::enc
