#include "mm/encoder/sequence_encoder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>

#include "frame_residual_encoder.h"
#include "hole_patch_encoder.h"
#include "inbetween_synthesis.h"
#include "keyframe_chain.h"
#include "keyframe_planner.h"
#include "missing_pixels.h"
#include "mm/analysis/metrics.h"
#include "mm/bitstream/alpha_mask.h"
#include "mm/bitstream/predicted_keyframe.h"
#include "mm/bitstream/stream.h"
#include "mm/core/hole_patch_decoder.h"
#include "mm/core/keyframe_decoder.h"
#include "mm/core/predicted_keyframe.h"
#include "mm/core/synthesize.h"
#include "planar_sequence.h"
#include "record_fields.h"
#include "sequence_keyframes.h"
#include "sequence_writer.h"

namespace mm::enc {
std::vector<std::size_t> keyframe_positions(std::size_t frame_count, int keyint) {
  if (keyint < 1) throw std::invalid_argument("keyint must be at least 1");
  std::vector<std::size_t> keys;
  for (std::size_t f = 0; f < frame_count; f += std::size_t(keyint)) keys.push_back(f);
  // The last frame is a keyframe too, so every frame lies between two.
  if (frame_count > 0 && keys.back() != frame_count - 1) keys.push_back(frame_count - 1);
  return keys;
}

namespace {

// A plan with its arcs drawn over the geometry fitted at some keyframe
// quality (planar_sequence.h), which the stream then carries.
struct ShapedPlan {
  KeyframePlan plan;
  std::vector<bs::NodeGeometry> geometry;
};

struct CodedSequence {
  const ShapedPlan* shape = nullptr;
  std::vector<EncodedKeyframe> keyframes;
  Corrections corrections;
  // Each frame's squared error as a decoder will show it (NaN: not measured).
  std::vector<double> frame_sse;
};

// The summed squared error of the frames that were rendered (the others
// have no truth to measure against), NaN when one of them was not measured.
double rendered_sse(const FrameSource& source, const std::vector<double>& frame_sse, std::size_t& frames) {
  double total = 0;
  frames = 0;
  for (std::size_t f = 0; f < frame_sse.size(); ++f)
    if (is_rendered(source, f)) total += frame_sse[f], ++frames;
  return total;
}

// The RGB PSNR of the sequence's rendered frames (their summed squared
// error), or NaN when a frame was not measured.
double sequence_psnr(const FrameSource& source, const std::vector<double>& frame_sse) {
  std::size_t frames = 0;
  const double total = rendered_sse(source, frame_sse, frames);
  if (std::isnan(total)) return total;
  const double samples = 3.0 * double(source.width) * double(source.height) * double(frames);
  return total == 0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 * samples / total);
}

// Frames after the last keyframe show it (a camera that stopped).
void tail_sse(const FrameSource& source, const KeyframePlan& plan,
              const std::vector<EncodedKeyframe>& keyframes, const std::vector<bs::NodeGeometry>& geometry,
              std::vector<double>& frame_sse) {
  if (plan.keys.back() + 1 >= source.frame_count) return;
  DecodedKeyframes decoded(keyframes, geometry, source.width, source.height);
  const RgbImage& last = decoded.get(plan.keys.size() - 1);
  RgbImage truth;
  DepthImage depth;
  for (std::size_t f = plan.keys.back() + 1; f < source.frame_count; ++f) {
    if (!is_rendered(source, f)) continue;
    source.load(f, truth, depth);
    frame_sse[f] = analysis::squared_error(last, truth);
  }
}

// What the corrections of an in-between cost.
struct CorrectionPrices {
  bool patches = false, residuals = false;
  HolePatchPrice patch;
  double residual_lambda = 0;
};

// The residual that carries frame `f`'s sent pixels (`mask` nonzero in
// `color`) onto its synthesis `out`, which it then updates.
std::optional<bs::FrameResidual> send_pixels(std::size_t f, RgbImage& out, const RgbImage& color,
                                             const std::vector<std::uint8_t>& mask,
                                             const KeyframeSettings& ks, const SequenceSettings& settings,
                                             const CorrectionPrices& price, SequenceStats& stats) {
  if (color.width != out.width || color.height != out.height || mask.size() != out.pixels.size() / 3)
    throw std::invalid_argument("frame " + std::to_string(f) + ": sent pixels do not match the frame size");
  FrameResidualDecision decision;
  // Priced like the other residuals; lossless keyframes, or none measured,
  // leave only the exact coding.
  std::optional<bs::FrameResidual> r =
      choose_sent_pixels(std::uint32_t(f), out, color, mask, ks, price.residual_lambda,
                         settings.exact_sent_pixels || price.residual_lambda <= 0, decision);
  stats.sent_pixel_frames += r.has_value();
  for (std::uint8_t m : mask) stats.sent_pixels += m != 0;
  stats.residual_frames += r.has_value();
  std::string error;
  if (r && !core::add_frame_residual(*r, out, error))
    throw std::runtime_error("frame " + std::to_string(f) + ": sent pixels do not decode: " + error);
  return r;
}

// The hole patches and residuals of every in-between, judged on what the
// decoder will show: synthesis from the decoded keyframes, then the patch,
// then the residual over what the patch leaves. A frame that was not
// rendered gets only the pixels rendered for it afterwards, if any.
Corrections plan_corrections(const FrameSource& source, const SequenceSettings& settings,
                             const KeyframeSettings& ks, const KeyframePlan& plan,
                             const std::vector<EncodedKeyframe>& coded,
                             const std::vector<bs::NodeGeometry>& geometry, const CorrectionPrices& price,
                             SequenceStats& stats, std::vector<double>& frame_sse,
                             const std::function<void(std::size_t)>& done) {
  Corrections corrections(source.frame_count);
  stats.patch_candidates = stats.patched_frames = stats.patch_tiles = stats.residual_frames = 0;
  stats.sent_pixel_frames = stats.sent_pixels = 0;
  RgbImage mosaic, truth;
  DepthImage depth;
  std::vector<std::uint8_t> holes(std::size_t(source.width) * std::size_t(source.height)), sent_mask;
  synthesize_inbetweens(source, settings, plan, coded, geometry,
                        [&](std::size_t f, RgbImage& out, const core::SynthesisStats& st,
                            const core::SynthesisScratch& scratch) {
                          FrameCorrections& c = corrections[f];
                          if (!is_rendered(source, f)) {
                            if (source.sent_pixels && source.sent_pixels(f, truth, sent_mask))
                              c.residual = send_pixels(f, out, truth, sent_mask, ks, settings, price, stats);
                            c.sent = c.residual.has_value();
                            if (done) done(f);
                            return;
                          }
                          // A hole: no source's block reached the pixel, so the fill guessed. (A
                          // face without blocks copies source 0 and has none.)
                          std::fill(holes.begin(), holes.end(), std::uint8_t{0});
                          if (!st.copied) {
                            const core::Layer &l0 = scratch.canvas.layer(0), &l1 = scratch.canvas.layer(1);
                            for (std::size_t p = 0; p < holes.size(); ++p)
                              holes[p] = !l0.covered[p] && !l1.covered[p];
                          }
                          source.load(f, truth, depth);
                          if (price.patches) {
                            HolePatchDecision decision;
                            c.patch = choose_hole_patch(std::uint32_t(f), out, truth,
                                                        settings.patch_any_tile ? nullptr : holes.data(), ks,
                                                        price.patch, settings.patch_tile_log2, decision);
                            stats.patch_candidates += decision.candidates;
                            if (c.patch) {
                              ++stats.patched_frames;
                              stats.patch_tiles += c.patch->tiles.size();
                              std::string error;
                              if (!core::apply_hole_patch(*c.patch, out, mosaic, error))
                                throw std::runtime_error("frame " + std::to_string(f) +
                                                         ": hole patch does not decode: " + error);
                            }
                          }
                          if (price.residuals) {
                            FrameResidualDecision decision;
                            c.residual = choose_frame_residual(std::uint32_t(f), out, truth, ks,
                                                               price.residual_lambda, decision);
                            stats.residual_frames += c.residual.has_value();
                            frame_sse[f] = decision.sse_after;
                          } else {
                            frame_sse[f] = analysis::squared_error(out, truth);
                          }
                          if (done) done(f);
                        });
  return corrections;
}

// One exchange rate between bits and squared error for every decision that
// trades them (blocks, sent pixels, keyframe placement): the keyframe codec's
// own, measured on the first frame. Sets stats.rd_lambda and, for the
// rate-distortion quadtree, settings.arc.rd_lambda; returns the hole patches'
// price (scaled by patch_lambda).
HolePatchPrice measure_rd_price(const FrameSource& source, SequenceSettings& settings, SequenceStats& stats) {
  RgbImage first;
  DepthImage depth;
  source.load(0, first, depth);
  HolePatchPrice price = measure_hole_patch_price(first, settings.keyframe, 1.0);
  stats.rd_lambda = price.lambda;
  if (settings.rd_quadtree) settings.arc.rd_lambda = price.lambda * settings.map_lambda;
  price.lambda *= settings.patch_lambda;
  return price;
}

std::vector<std::size_t> rendered_frames(const FrameSource& source) {
  std::vector<std::size_t> frames;
  for (std::size_t f = 0; f < source.frame_count; ++f)
    if (is_rendered(source, f)) frames.push_back(f);
  return frames;
}

// Keyframes need their pixels: `keys`, once checked that each was rendered.
std::vector<std::size_t> rendered_keys(const FrameSource& source, const std::vector<std::size_t>& keys) {
  std::string missing;
  std::size_t count = 0;
  for (std::size_t f : keys)
    if (!is_rendered(source, f) && ++count <= 8) missing += (missing.empty() ? "" : ", ") + std::to_string(f);
  if (count > 0)
    throw std::invalid_argument(std::to_string(count) + " keyframe(s) were not rendered (frame " + missing +
                                (count > 8 ? ", ..." : "") +
                                "): render them, or choose keyframes among the rendered frames");
  return keys;
}

// Where the keyframes go: where the caller says; every keyint frames; by
// rate and distortion; or where the in-betweens would fall below the PSNR
// target. Both searches judge in-betweens by their pixels, so when some were
// not rendered, the rendered frames are the keyframes.
KeyframePlan plan_keyframes(const FrameSource& source, const SequenceSettings& settings,
                            const KeyframePrice& price, const std::function<void(std::size_t)>& planned) {
  if (!settings.keyframes.empty())
    return plan_listed(source, settings, rendered_keys(source, settings.keyframes));
  if (settings.adaptive_keyframes && rendered_frames(source).size() < source.frame_count)
    return plan_listed(source, settings, rendered_frames(source));
  if (!settings.adaptive_keyframes)
    return plan_listed(source, settings,
                       rendered_keys(source, keyframe_positions(source.frame_count, settings.keyint)));
  if (settings.rd_keyframes) return plan_rate_distortion(source, settings, price, planned);
  return plan_adaptive(source, settings, planned);
}

void record_plan(const FrameSource& source, const SequenceSettings& settings, const KeyframePlan& plan,
                 SequenceStats& stats) {
  stats.frames = source.frame_count;
  stats.keyframes = plan.keys.size();
  stats.faces = plan.arcs.size();
  stats.keyframe_indices = plan.keys;
  stats.arcs_tried = plan.arcs_tried;
  stats.keyframe_quality = settings.keyframe.lossless ? -1 : settings.keyframe.quality;
  stats.rendered_frames = rendered_frames(source).size();
}

void check_settings(const FrameSource& source, const SequenceSettings& settings) {
  if (source.frame_count == 0) throw std::invalid_argument("a sequence needs at least one frame");
  if (settings.target_bytes > 0 && settings.keyframe.lossless)
    throw std::invalid_argument("a size target needs lossy keyframes");
  if (settings.target_psnr > 0 && settings.keyframe.lossless)
    throw std::invalid_argument("a PSNR target needs lossy keyframes (lossless ones are exact)");
  if (settings.target_psnr > 0 && settings.target_bytes > 0)
    throw std::invalid_argument("a stream has a size target or a PSNR target, not both");
  if (settings.target_psnr > 0 && settings.alpha)
    throw std::invalid_argument("a PSNR target needs a stream without alpha");
  if (settings.alpha && settings.hole_patches)
    throw std::invalid_argument("a stream with alpha has no hole patches (a sprite's holes are transparent)");
  const std::vector<std::size_t>& keys = settings.keyframes;
  const std::size_t last = source.frame_count - 1;
  if (!keys.empty() && (keys.front() != 0 || keys.back() != last ||
                        std::adjacent_find(keys.begin(), keys.end(), std::greater_equal<>()) != keys.end()))
    throw std::invalid_argument("the keyframes must increase from frame 0 to the last frame, " +
                                std::to_string(last));
  for (std::size_t f : {std::size_t{0}, last})
    if (!is_rendered(source, f))
      throw std::invalid_argument(
          "frame " + std::to_string(f) +
          " was not rendered: the first and last frames are keyframes and need colour");
  if (settings.alpha && rendered_frames(source).size() < source.frame_count)
    throw std::invalid_argument("a stream with alpha needs every frame rendered");
}

// Codes a planned sequence at a keyframe quality (keyframes, then the
// in-betweens' corrections), and searches the quality for a target.
class PlanCoder {
 public:
  PlanCoder(const FrameSource& source, const SequenceSettings& settings, const KeyframePlan& plan,
            const HolePatchPrice& price, SequenceStats& stats)
      : source_(source), settings_(settings), plan_(plan), price_(price), stats_(stats) {}

  // The plan drawn over the geometry of keyframe quality `quality`, fitted
  // the first time its class is asked for.
  const ShapedPlan& shape_for(int quality) {
    const int key = settings_.planar_geometry ? geometry_class(settings_, quality) : -1;
    auto it = shapes_.find(key);
    if (it != shapes_.end()) return it->second;
    ShapedPlan& shape = shapes_[key];
    shape.plan = plan_;
    if (settings_.planar_geometry) {
      SequenceSettings at = settings_;
      at.keyframe.quality = quality;
      shape.geometry = planarise_plan(source_, at, shape.plan);
    }
    return shape;
  }

  // At `ks`, keyframe choices at the keyframe codec's own slope `lambda`
  // there. Residuals compete with the keyframes' quality, whose bits also
  // lift every in-between drawn from them, so they use the whole sequence's
  // slope (measure_slope).
  CodedSequence code_at(const KeyframeSettings& ks, double lambda,
                        const std::function<void(std::size_t)>& keyed = {},
                        const std::function<void(std::size_t)>& corrected = {}) {
    const double residual_lambda =
        residuals_wanted_ ? measure_slope(ks, lambda) * settings_.residual_lambda : 0.0;
    if (residuals_wanted_) stats_.residual_rd_lambda = residual_lambda;
    return code_with(ks, lambda, residuals_wanted_, residual_lambda, keyed, corrected);
  }

  std::size_t stream_size(const CodedSequence& c) const {
    SequenceStats scratch;
    return write_stream(source_, settings_, c.shape->plan, c.keyframes, c.shape->geometry, scratch,
                        c.corrections)
        .size();
  }

  // The quality in [0, 100] that `meets` accepts, the lowest one when
  // `lowest`, else the highest, by bisection (the sizes and PSNRs grow with
  // the quality nearly always; where they do not, it still ends on one that
  // is accepted, if any). Returns -1 when none is; `coded` and the stats are
  // then those of the last quality tried.
  int search_quality(bool lowest, const std::function<bool(const CodedSequence&)>& meets,
                     const std::function<void(int)>& tried, CodedSequence& coded) {
    KeyframeSettings ks = settings_.keyframe;
    int lo = 0, hi = 100, best_quality = -1, step = 0;
    CodedSequence best;
    SequenceStats best_stats;  // the counts of the stream kept, not of the last one tried
    while (lo <= hi) {
      ks.quality = lowest ? (lo + hi) / 2 : (lo + hi + 1) / 2;
      coded = code_at(ks, keyframe_lambda(source_, ks, 0));
      tried(++step);
      const bool accepted = meets(coded);
      if (accepted) {
        best = std::move(coded);
        best_stats = stats_;
        best_quality = ks.quality;
      }
      if (accepted == lowest)
        hi = ks.quality - 1;
      else
        lo = ks.quality + 1;
    }
    if (best_quality >= 0) {
      coded = std::move(best);
      stats_ = best_stats;
    }
    return best_quality;
  }

 private:
  CodedSequence code_with(const KeyframeSettings& ks, double lambda, bool residuals, double residual_lambda,
                          const std::function<void(std::size_t)>& keyed,
                          const std::function<void(std::size_t)>& corrected) {
    CodedSequence c;
    c.shape = &shape_for(ks.quality);
    const KeyframePlan& plan = c.shape->plan;
    const std::vector<bs::NodeGeometry>& geometry = c.shape->geometry;
    c.frame_sse.assign(source_.frame_count, std::nan(""));
    c.keyframes = code_keyframes(source_, plan, geometry, ks, settings_, lambda, stats_, c.frame_sse, keyed);
    // Residuals need the in-betweens synthesised; so does measuring them.
    if (patches_wanted_ || residuals || measuring_ || residuals_wanted_ || source_.sent_pixels) {
      const CorrectionPrices prices{patches_wanted_, residuals, price_, residual_lambda};
      c.corrections = plan_corrections(source_, settings_, ks, plan, c.keyframes, geometry, prices, stats_,
                                       c.frame_sse, corrected);
      tail_sse(source_, plan, c.keyframes, geometry, c.frame_sse);
    }
    return c;
  }

  // The sequence's squared error saved per bit when the keyframe quality
  // rises by 10 (falls, at the top), residuals left out.
  double measure_slope(const KeyframeSettings& ks, double lambda) {
    KeyframeSettings other = ks;
    other.quality = ks.quality <= 90 ? ks.quality + 10 : ks.quality - 10;
    double sse[2] = {0, 0}, bits[2] = {0, 0};
    for (int i = 0; i < 2; ++i) {
      const KeyframeSettings& at = i == 0 ? ks : other;
      const CodedSequence c =
          code_with(at, i == 0 ? lambda : keyframe_lambda(source_, at, 0), false, 0, {}, {});
      std::size_t frames = 0;
      sse[i] = rendered_sse(source_, c.frame_sse, frames);
      bits[i] = 8.0 * double(stream_size(c));
    }
    const double slope = (sse[0] - sse[1]) / (bits[1] - bits[0]);
    return std::isfinite(slope) && slope > lambda ? slope : lambda;
  }

  const FrameSource& source_;
  const SequenceSettings& settings_;
  const KeyframePlan& plan_;          // the keyframes and arcs, before any geometry
  std::map<int, ShapedPlan> shapes_;  // by geometry class
  const HolePatchPrice& price_;
  SequenceStats& stats_;
  const bool patches_wanted_ = settings_.hole_patches && settings_.target_bytes == 0;
  const bool residuals_wanted_ =
      settings_.frame_residuals && !settings_.keyframe.lossless && !settings_.alpha;
  // The stream's quality as the decoder will show it: needed to aim at a
  // PSNR, reported when the in-betweens are synthesised anyway.
  const bool measuring_ = settings_.target_psnr > 0;
};

}  // namespace

std::vector<std::uint8_t> encode_sequence(const FrameSource& source, const SequenceSettings& requested,
                                          SequenceStats& stats, const EncodeProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  stats = SequenceStats{};
  check_settings(source, requested);
  SequenceSettings settings = requested;
  const bool patches_wanted = settings.hole_patches && settings.target_bytes == 0;
  const bool rd_plan = settings.adaptive_keyframes && settings.rd_keyframes;
  HolePatchPrice price;
  if (patches_wanted || settings.rd_quadtree || rd_plan) price = measure_rd_price(source, settings, stats);
  // Progress: half the bar for planning, a quarter for coding keyframes, a
  // quarter for hole patches and residuals.
  const std::size_t total = source.frame_count;
  const auto report = [&](std::size_t done) {
    if (progress) progress(done, total);
  };
  KeyframePlan plan =
      plan_keyframes(source, settings, {stats.rd_lambda, price.bits_per_px, price.coded_sse_per_px},
                     [&](std::size_t k) { report(k / 2); });
  record_plan(source, settings, plan, stats);
  PlanCoder coder(source, settings, plan, price, stats);
  CodedSequence coded;
  const auto searched = [&](int step) { report(std::min(total, total * std::size_t(8 + step) / 16)); };
  if (settings.target_psnr > 0) {
    // --psnr-target alone: the lowest quality whose whole stream, as the
    // decoder will show it, reaches the target (or 100 when none does).
    const int q = coder.search_quality(
        true,
        [&](const CodedSequence& c) { return sequence_psnr(source, c.frame_sse) >= settings.target_psnr; },
        searched, coded);
    stats.target_met = q >= 0;
    stats.keyframe_quality = q >= 0 ? q : 100;
  } else if (settings.target_bytes > 0) {
    // --bitrate: the highest quality whose whole stream fits (or 0, the
    // smallest stream there is).
    const int q = coder.search_quality(
        false, [&](const CodedSequence& c) { return coder.stream_size(c) <= settings.target_bytes; },
        searched, coded);
    stats.target_met = q >= 0;
    stats.keyframe_quality = std::max(q, 0);
  } else {
    coded = coder.code_at(
        settings.keyframe, keyframe_lambda(source, settings.keyframe, stats.rd_lambda),
        [&](std::size_t k) { report(total / 2 + (plan.keys[k] + 1) / 4); },
        [&](std::size_t f) { report(total * 3 / 4 + f / 4); });
  }
  const ShapedPlan& shape = *coded.shape;
  std::vector<std::uint8_t> bytes =
      write_stream(source, settings, shape.plan, coded.keyframes, shape.geometry, stats, coded.corrections);
  stats.encoder_psnr = sequence_psnr(source, coded.frame_sse);
  if (settings.on_missing_pixels)
    report_missing_pixels(source, settings, shape.plan, coded.keyframes, shape.geometry, stats);
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report(total);
  return bytes;
}

}  // namespace mm::enc
