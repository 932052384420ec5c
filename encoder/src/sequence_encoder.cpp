#include "mm/encoder/sequence_encoder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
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

// The keyframe exchange rate between squared error and bits, measured on
// the first keyframe when the sequence has not measured it already.
double keyframe_lambda(const FrameSource& source, const KeyframeSettings& settings, double measured) {
  if (measured > 0 || settings.lossless) return measured;
  RgbImage first;
  DepthImage depth;
  source.load(0, first, depth);
  return measure_hole_patch_price(first, settings, 1.0).lambda;
}

// Every keyframe of the plan, coded with `settings` (with `alpha`, each with
// its alpha mask): intra, or predicted from the one before through its
// geometry (spec.md 5.6.3) where that costs less, with an intra keyframe at
// least every `intra_every` (bounding what a seek decodes).
std::vector<EncodedKeyframe> code_keyframes(const FrameSource& source, const KeyframePlan& plan,
                                            const std::vector<bs::NodeGeometry>& geometry,
                                            const KeyframeSettings& settings,
                                            const SequenceSettings& sequence, double lambda,
                                            SequenceStats& stats, std::vector<double>& frame_sse,
                                            const std::function<void(std::size_t)>& done = {}) {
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

// What an in-between gets beyond its synthesis: sent pixels, a residual.
struct FrameCorrections {
  std::optional<bs::HolePatch> patch;
  std::optional<bs::FrameResidual> residual;
  bool sent = false;  // the residual carries pixels rendered after encoding
};
using Corrections = std::vector<FrameCorrections>;  // by frame; may be empty

struct CodedSequence {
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

// Bytes that `write` adds to the stream.
template <class Write>
std::size_t bytes_written(const bs::StreamWriter& writer, Write&& write) {
  const std::size_t before = writer.size();
  write();
  return writer.size() - before;
}

// Keyframe `k` of the plan (frame `frame`) and its frame record.
void write_node(bs::StreamWriter& writer, const FrameSource& source, std::size_t k, std::size_t frame,
                const EncodedKeyframe& coded, const std::vector<bs::NodeGeometry>& geometry,
                SequenceStats& stats) {
  bs::Node node;
  node.node_id = std::uint32_t(k);
  node.frame_index = std::uint32_t(frame);
  node.camera = node_camera(source.camera(frame));
  if (source.lattice) std::tie(node.lattice_col, node.lattice_row) = source.lattice(frame);
  node.keyframe_codec = coded.codec;
  node.payload = coded.payload;
  node.alpha = coded.alpha;
  const std::size_t node_bytes = bytes_written(writer, [&] { writer.node(node); });
  stats.bytes_keyframes += node_bytes;
  if (coded.codec == bs::kKeyframePredicted) stats.bytes_predicted_keyframes += node_bytes;
  stats.bytes_other +=
      bytes_written(writer, [&] { writer.frame(bs::node_frame(std::uint32_t(frame), std::uint32_t(k))); });
  // After the keyframe's own frame record, so a player shows the keyframe
  // before it has the geometry that only the faces need.
  if (k < geometry.size()) {
    stats.bytes_maps += bytes_written(writer, [&] { writer.geometry(geometry[k]); });
    // A node's blocks are counted once, here, not in every face that draws them.
    stats.geometry_blocks += geometry[k].blocks.size();
    stats.blocks += geometry[k].blocks.size();
    for (const bs::Block& b : geometry[k].blocks) {
      const int size = 1 << b.size_log2;
      stats.block_pixels +=
          std::size_t(std::min(size, source.width - b.x)) * std::size_t(std::min(size, source.height - b.y));
    }
  }
}

// Frame `f`, the `i`-th in-between of `arc`, preceded by its hole patch and
// residual if it has them.
void write_face_frame(bs::StreamWriter& writer, std::size_t f, std::size_t i, const bs::Face& face,
                      const ArcEncoding& arc, const Corrections& corrections, SequenceStats& stats) {
  bs::FrameRecord record =
      bs::face_frame(std::uint32_t(f), face.face_id, arc.t[i],
                     bs::uses_projective_params(face.motion_model) ? arc.projective[i]
                                                                   : std::vector<bs::ProjectiveParams>{});
  if (i < arc.param_shifts.size()) {
    record.params_coded = true;
    record.param_shifts = arc.param_shifts[i];
  }
  if (f < corrections.size() && corrections[f].patch) {
    stats.bytes_holes += bytes_written(writer, [&] { writer.patch(*corrections[f].patch); });
    record.hole_patch_count |= bs::kFramePatched;
  }
  if (f < corrections.size() && corrections[f].residual) {
    const std::size_t bytes = bytes_written(writer, [&] { writer.residual(*corrections[f].residual); });
    stats.bytes_residuals += bytes;
    if (corrections[f].sent) stats.bytes_sent_pixels += bytes;
    record.hole_patch_count |= bs::kFrameResidual;
  }
  stats.bytes_other += bytes_written(writer, [&] { writer.frame(record); });
}

void count_arc(const ArcEncoding& arc, SequenceStats& stats) {
  const bool planar = arc.face.motion_model == bs::kMotionModelPlanar;
  stats.blocks += planar ? 0 : arc.face.blocks.size();
  stats.block_pixels += planar ? 0 : arc.stats.pixels;
  stats.quadratic_blocks += arc.stats.quadratic_blocks;
  stats.projective_faces += arc.stats.motion_model == 1;
  stats.planar_faces += arc.face.motion_model == bs::kMotionModelPlanar;
  stats.priority_violations += arc.stats.priority_violations;
}

// The face of the arc from keyframe k - 1 to keyframe k, and its in-between
// frames.
void write_arc(bs::StreamWriter& writer, const SequenceSettings& settings, const KeyframePlan& plan,
               std::size_t k, const Corrections& corrections, SequenceStats& stats) {
  const ArcEncoding& arc = plan.arcs[k - 1];
  const std::size_t a = plan.keys[k - 1], b = plan.keys[k];
  bs::Face face = arc.face;
  face.face_id = std::uint32_t(k - 1);
  face.node_ids = {std::uint32_t(k - 1), std::uint32_t(k), 0};
  face.resampling = settings.bilinear ? 1 : 0;
  stats.bytes_maps += bytes_written(writer, [&] { writer.face(face, settings.zstd_level); });
  for (std::size_t f = a + 1; f < b; ++f)
    write_face_frame(writer, f, f - a - 1, face, arc, corrections, stats);
  count_arc(arc, stats);
}

// The stream of a planned sequence with its keyframes coded; fills the size
// figures of `stats`.
std::vector<std::uint8_t> write_stream(const FrameSource& source, const SequenceSettings& settings,
                                       const KeyframePlan& plan, const std::vector<EncodedKeyframe>& coded,
                                       const std::vector<bs::NodeGeometry>& geometry, SequenceStats& stats,
                                       const Corrections& corrections = {}) {
  const std::vector<std::size_t>& keys = plan.keys;
  bs::SequenceHeader header =
      sequence_header(source, settings.fps_num, settings.fps_den, keys.size(), plan.arcs.size());
  header.alpha = settings.alpha;
  bs::StreamWriter writer(header);
  stats.bytes_keyframes = stats.bytes_maps = stats.bytes_other = stats.bytes_holes = 0;
  stats.bytes_residuals = stats.bytes_sent_pixels = 0;
  stats.bytes_predicted_keyframes = 0;
  stats.blocks = stats.block_pixels = stats.quadratic_blocks = stats.projective_faces = 0;
  stats.planar_faces = stats.geometry_blocks = 0;
  stats.priority_violations = 0;
  write_node(writer, source, 0, keys[0], coded[0], geometry, stats);
  for (std::size_t k = 1; k < keys.size(); ++k) {
    write_node(writer, source, k, keys[k], coded[k], geometry, stats);
    write_arc(writer, settings, plan, k, corrections, stats);
  }
  // A camera that has stopped: the remaining frames show the last keyframe.
  const std::size_t before = writer.size();
  for (std::size_t f = keys.back() + 1; f < source.frame_count; ++f)
    writer.frame(bs::node_frame(std::uint32_t(f), std::uint32_t(keys.size() - 1)));
  std::vector<std::uint8_t> bytes = writer.finish();
  stats.bytes_other += bytes.size() - before + bs::kFileHeaderSize;
  stats.bytes_total = bytes.size();
  return bytes;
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

// Each in-between that was not rendered, with what morphing cannot make of
// it in the stream as coded, for the caller to render.
void report_missing_pixels(const FrameSource& source, const SequenceSettings& settings,
                           const KeyframePlan& plan, const std::vector<EncodedKeyframe>& coded,
                           const std::vector<bs::NodeGeometry>& geometry, SequenceStats& stats) {
  stats.missing_pixels = 0;
  synthesize_inbetweens(
      source, settings, plan, coded, geometry,
      [&](std::size_t f, RgbImage&, const core::SynthesisStats& st, const core::SynthesisScratch& scratch) {
        if (is_rendered(source, f)) return;
        const MissingPixels m = missing_pixels(st, scratch, settings.disagreement_levels);
        stats.missing_pixels += m.total;
        settings.on_missing_pixels(f, m);
      });
}

}  // namespace

std::vector<std::uint8_t> encode_sequence(const FrameSource& source, const SequenceSettings& requested,
                                          SequenceStats& stats, const EncodeProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  stats = SequenceStats{};
  check_settings(source, requested);
  SequenceSettings settings = requested;
  const bool patches_wanted = settings.hole_patches && settings.target_bytes == 0;
  const bool residuals_wanted = settings.frame_residuals && !settings.keyframe.lossless && !settings.alpha;
  // The stream's quality as the decoder will show it: needed to aim at a
  // PSNR, reported when the in-betweens are synthesised anyway.
  const bool measuring = settings.target_psnr > 0;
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
  std::vector<bs::NodeGeometry> geometry;
  if (settings.planar_geometry) geometry = planarise_plan(source, settings, plan);
  // Keyframes and corrections at one quality, each choice at the exchange
  // rate of the keyframe codec there.
  // Keyframes and corrections at one quality. Keyframe choices use the
  // keyframe codec's own slope there; residuals compete with the keyframes'
  // quality, whose bits also lift every in-between drawn from them, so they
  // use the whole sequence's slope (measure_slope).
  const auto code_with = [&](const KeyframeSettings& ks, double lambda, bool residuals,
                             double residual_lambda, const std::function<void(std::size_t)>& keyed,
                             const std::function<void(std::size_t)>& corrected) {
    CodedSequence c;
    c.frame_sse.assign(source.frame_count, std::nan(""));
    c.keyframes = code_keyframes(source, plan, geometry, ks, settings, lambda, stats, c.frame_sse, keyed);
    // Residuals need the in-betweens synthesised; so does measuring them.
    if (patches_wanted || residuals || measuring || residuals_wanted || source.sent_pixels) {
      const CorrectionPrices prices{patches_wanted, residuals, price, residual_lambda};
      c.corrections = plan_corrections(source, settings, ks, plan, c.keyframes, geometry, prices, stats,
                                       c.frame_sse, corrected);
      tail_sse(source, plan, c.keyframes, geometry, c.frame_sse);
    }
    return c;
  };
  // The sequence's squared error saved per bit when the keyframe quality
  // rises by 10 (falls, at the top), residuals left out.
  const auto measure_slope = [&](const KeyframeSettings& ks, double lambda) {
    KeyframeSettings other = ks;
    other.quality = ks.quality <= 90 ? ks.quality + 10 : ks.quality - 10;
    double sse[2] = {0, 0}, bits[2] = {0, 0};
    for (int i = 0; i < 2; ++i) {
      const KeyframeSettings& at = i == 0 ? ks : other;
      const CodedSequence c =
          code_with(at, i == 0 ? lambda : keyframe_lambda(source, at, 0), false, 0, {}, {});
      std::size_t frames = 0;
      sse[i] = rendered_sse(source, c.frame_sse, frames);
      SequenceStats scratch;
      bits[i] =
          8.0 *
          double(write_stream(source, settings, plan, c.keyframes, geometry, scratch, c.corrections).size());
    }
    const double slope = (sse[0] - sse[1]) / (bits[1] - bits[0]);
    return std::isfinite(slope) && slope > lambda ? slope : lambda;
  };
  const auto code_at = [&](const KeyframeSettings& ks, double lambda,
                           const std::function<void(std::size_t)>& keyed,
                           const std::function<void(std::size_t)>& corrected) {
    const double residual_lambda =
        residuals_wanted ? measure_slope(ks, lambda) * settings.residual_lambda : 0.0;
    if (residuals_wanted) stats.residual_rd_lambda = residual_lambda;
    return code_with(ks, lambda, residuals_wanted, residual_lambda, keyed, corrected);
  };
  CodedSequence coded;
  if (settings.target_psnr > 0) {
    // --psnr-target alone: the lowest quality whose whole stream, as the
    // decoder will show it, reaches the target (or 100 when none does).
    KeyframeSettings ks = settings.keyframe;
    int lo = 0, hi = 100, best_quality = -1, step = 0;
    CodedSequence best;
    SequenceStats best_stats;
    while (lo <= hi) {
      ks.quality = (lo + hi) / 2;
      coded = code_at(ks, keyframe_lambda(source, ks, 0), {}, {});
      report(std::min(total, total * (8 + ++step) / 16));
      if (sequence_psnr(source, coded.frame_sse) >= settings.target_psnr) {
        best = std::move(coded);
        best_stats = stats;
        best_quality = ks.quality;
        hi = ks.quality - 1;
      } else {
        lo = ks.quality + 1;
      }
    }
    if (best_quality >= 0) {
      coded = std::move(best);
      stats = best_stats;
    }
    stats.target_met = best_quality >= 0;
    stats.keyframe_quality = best_quality >= 0 ? best_quality : 100;
  } else if (settings.target_bytes > 0) {
    // --bitrate: the highest quality whose whole stream fits. Sizes grow
    // with quality nearly always; where they do not, the bisection still
    // ends on a quality that fits (or on 0, the smallest stream there is).
    KeyframeSettings ks = settings.keyframe;
    int lo = 0, hi = 100, best_quality = -1, step = 0;
    CodedSequence best;
    SequenceStats best_stats;  // the counts of the stream kept, not of the last one tried
    while (lo <= hi) {
      ks.quality = (lo + hi + 1) / 2;
      coded = code_at(ks, keyframe_lambda(source, ks, 0), {}, {});
      SequenceStats scratch;
      const std::size_t size =
          write_stream(source, settings, plan, coded.keyframes, geometry, scratch, coded.corrections).size();
      report(std::min(total, total * (8 + ++step) / 16));
      if (size <= settings.target_bytes) {
        best = std::move(coded);
        best_stats = stats;
        best_quality = ks.quality;
        lo = ks.quality + 1;
      } else {
        hi = ks.quality - 1;
      }
    }
    if (best_quality >= 0) {
      coded = std::move(best);
      stats = best_stats;
    }
    stats.target_met = best_quality >= 0;
    stats.keyframe_quality = std::max(best_quality, 0);
  } else {
    coded = code_at(
        settings.keyframe, keyframe_lambda(source, settings.keyframe, stats.rd_lambda),
        [&](std::size_t k) { report(total / 2 + (plan.keys[k] + 1) / 4); },
        [&](std::size_t f) { report(total * 3 / 4 + f / 4); });
  }
  std::vector<std::uint8_t> bytes =
      write_stream(source, settings, plan, coded.keyframes, geometry, stats, coded.corrections);
  stats.encoder_psnr = sequence_psnr(source, coded.frame_sse);
  if (settings.on_missing_pixels)
    report_missing_pixels(source, settings, plan, coded.keyframes, geometry, stats);
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report(total);
  return bytes;
}

}  // namespace mm::enc
