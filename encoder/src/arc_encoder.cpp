#include "mm/encoder/arc_encoder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mm/bitstream/block_list.h"
#include "mm/bitstream/fixed_point.h"
#include "mm/encoder/correspondence.h"
#include "priority.h"
#include "projective_model.h"
#include "quadtree.h"
#include "trajectory_fit.h"

namespace mm::enc {
namespace {

std::int32_t quantise(double px) {
  const double q = std::round(px * bs::kOffsetOne);
  return std::int32_t(std::clamp(q, double(-bs::kMaxCoefficient), double(bs::kMaxCoefficient)));
}

std::uint32_t quantise_t(double t) {
  return std::uint32_t(std::lround(std::clamp(t, 0.0, 1.0) * bs::kTOne));
}

double largest_displacement(const PixelTracks& t) {
  double m = 0;
  for (const glm::vec2& d : t.displacement) m = std::max(m, double(std::max(std::abs(d.x), std::abs(d.y))));
  return m;
}

// True if the block, moved by its mean displacement, reaches the frame in at
// least one in-between frame: blocks that never do need not be sent.
bool lands_in_some_frame(const QuadBlock& b, int frames, int width, int height) {
  const double size = double(1 << b.size_log2);
  for (int k = 0; k < frames; ++k) {
    const glm::dvec2 d = b.mean[std::size_t(k)];
    if (b.x + d.x + size > -1 && b.x + d.x < width + 1 && b.y + d.y + size > -1 && b.y + d.y < height + 1)
      return true;
  }
  return false;
}

}  // namespace

ArcEncoding encode_arc(const SourceView& a, const SourceView& b, const std::vector<Camera>& inbetween,
                       const ArcSettings& settings) {
  ArcEncoding enc;
  const int frames = int(inbetween.size());
  std::vector<Camera> targets_a = inbetween, targets_b = inbetween;
  targets_a.push_back(b.camera);
  targets_b.push_back(a.camera);
  const PixelTracks ta = track_pixels(a, targets_a);
  const PixelTracks tb = track_pixels(b, targets_b);

  const std::vector<double> t = fit_frame_parameters(ta, tb);
  for (double v : t) enc.t.push_back(quantise_t(v));

  // Still camera: nothing moves by even 1/32 px, so send no blocks.
  if (std::max(largest_displacement(ta), largest_displacement(tb)) < 1.0 / 32) {
    enc.stats.still = true;
    return enc;
  }

  const PriorityFrame common = common_frame(a.camera, b.camera);
  struct Candidate {
    QuadBlock quad;
    int source;
    Trajectory fit;
    double projective_error = 0;
  };
  std::vector<Candidate> candidates;
  std::vector<double> disparities;
  for (int src = 0; src < 2; ++src) {
    const PixelTracks& tracks = src == 0 ? ta : tb;
    std::vector<float> weight;
    QuadtreeRd rd;
    if (settings.rd_lambda > 0) {
      weight = misplacement_weight(*(src == 0 ? a : b).color);
      rd.weight = &weight;
      rd.lambda = settings.rd_lambda;
      rd.shown_targets = frames;
      rd.max_spread = settings.rd_max_spread_px;
    }
    std::vector<QuadBlock> blocks = quadtree_blocks(tracks, settings.threshold_px, settings.max_block_log2,
                                                    settings.rd_lambda > 0 ? &rd : nullptr);
    std::vector<double> s(std::size_t(frames) + 1);
    for (int k = 0; k < frames; ++k)
      s[std::size_t(k)] = src == 0 ? t[std::size_t(k)] : 1.0 - t[std::size_t(k)];
    s[std::size_t(frames)] = 1.0;
    for (QuadBlock& qb : blocks) {
      if (frames > 0 && !lands_in_some_frame(qb, frames, tracks.width, tracks.height)) continue;
      const Trajectory fit =
          fit_trajectory(s, qb.mean, settings.allow_quadratic, settings.quadratic_tolerance_px);
      disparities.push_back(qb.disparity);
      candidates.push_back({std::move(qb), src, fit, 0});
    }
  }

  // The projective model: every frame's camera seen from each source, in
  // fixed point, and how close it puts each block.
  const double unit = parallax_unit(std::move(disparities));
  bool projective_ok = settings.motion_model != 0;
  std::vector<std::array<ProjectiveReal, 2>> real(static_cast<std::size_t>(frames));
  std::vector<std::vector<bs::ProjectiveParams>> fixed(std::size_t(frames),
                                                       std::vector<bs::ProjectiveParams>(2));
  std::array<std::array<bs::ProjectiveParams, 2>, 2> endpoints;
  if (projective_ok) {
    for (int k = 0; k < frames; ++k)
      for (int src = 0; src < 2; ++src) {
        real[std::size_t(k)][std::size_t(src)] =
            projective_between(src == 0 ? a.camera : b.camera, inbetween[std::size_t(k)]);
        projective_ok &= quantise_projective(real[std::size_t(k)][std::size_t(src)], unit,
                                             fixed[std::size_t(k)][std::size_t(src)]);
      }
    for (int src = 0; src < 2; ++src)
      for (int end = 0; end < 2; ++end)
        projective_ok &= quantise_projective(
            projective_between(src == 0 ? a.camera : b.camera, end == 0 ? a.camera : b.camera), unit,
            endpoints[std::size_t(src)][std::size_t(end)]);
  }
  double error_sum[2] = {0, 0};
  for (Candidate& c : candidates) {
    error_sum[0] += c.fit.max_error;
    if (!projective_ok) continue;
    const int size = 1 << c.quad.size_log2;
    const double u = 0.5 * (c.quad.x + std::min(c.quad.x + size, ta.width));
    const double v = 0.5 * (c.quad.y + std::min(c.quad.y + size, ta.height));
    const double d = std::round(c.quad.disparity / unit) * unit;
    for (int k = 0; k < frames; ++k) {
      glm::dvec2 disp;
      if (!projective_displacement_real(real[std::size_t(k)][std::size_t(c.source)], u, v, d, disp)) {
        c.projective_error = 1e9;
        break;
      }
      c.projective_error = std::max(c.projective_error, glm::length(disp - c.quad.mean[std::size_t(k)]));
    }
    error_sum[1] += c.projective_error;
  }
  const double n_candidates = std::max<double>(1.0, double(candidates.size()));
  enc.stats.model_error_px[0] = error_sum[0] / n_candidates;
  enc.stats.model_error_px[1] = projective_ok ? error_sum[1] / n_candidates : 0.0;
  const int model = !projective_ok               ? 0
                    : settings.motion_model == 1 ? 1
                                                 : (error_sum[1] < error_sum[0] ? 1 : 0);
  enc.stats.motion_model = model;

  std::vector<PrioritisedBlock> all;
  for (const Candidate& c : candidates) {
    const QuadBlock& qb = c.quad;
    const int src = c.source;
    PrioritisedBlock pb;
    bs::Block& blk = pb.block;
    blk.x = std::uint16_t(qb.x);
    blk.y = std::uint16_t(qb.y);
    blk.size_log2 = std::uint8_t(qb.size_log2);
    blk.source = std::uint8_t(src);
    if (model == 1) {
      blk.parallax = std::uint16_t(std::clamp(std::lround(qb.disparity / unit), 0L, 65535L));
      enc.stats.max_fit_error_px = std::max(enc.stats.max_fit_error_px, c.projective_error);
    } else {
      blk.linear_x = quantise(c.fit.linear.x);
      blk.linear_y = quantise(c.fit.linear.y);
      blk.has_quadratic = c.fit.has_quadratic;
      if (c.fit.has_quadratic) {
        blk.quadratic_x = quantise(c.fit.quadratic.x);
        blk.quadratic_y = quantise(c.fit.quadratic.y);
        ++enc.stats.quadratic_blocks;
      }
      enc.stats.max_fit_error_px = std::max(enc.stats.max_fit_error_px, c.fit.max_error);
    }
    pb.world = qb.world;
    pb.depth = common.depth(qb.world);
    ++enc.stats.blocks[src];
    const int size = 1 << qb.size_log2;
    enc.stats.pixels +=
        std::size_t(std::min(size, ta.width - qb.x)) * std::size_t(std::min(size, ta.height - qb.y));
    all.push_back(pb);
  }
  enc.face.motion_model = std::uint8_t(model);
  if (model == 1) {
    enc.projective = fixed;
    for (std::size_t src = 0; src < 2; ++src)
      for (std::size_t end = 0; end < 2; ++end) enc.face.endpoints[src][end] = endpoints[src][end];
  }
  order_back_to_front(all);
  // The stream does not carry the order: decoders derive it from the labels.
  const int root_log2 = settings.max_block_log2;
  std::stable_sort(all.begin(), all.end(), [root_log2](const PrioritisedBlock& p, const PrioritisedBlock& q) {
    return bs::drawn_before(p.block, q.block, root_log2);
  });
  if (settings.check_priority) {
    for (int k = 0; k < frames; ++k)
      enc.stats.priority_violations +=
          count_priority_violations(all, enc.face.motion_model, inbetween[std::size_t(k)],
                                    core::face_params(enc.face, enc.t[std::size_t(k)],
                                                      model == 1 ? &enc.projective[std::size_t(k)] : nullptr),
                                    ta.width, ta.height);
  }
  enc.face.source_count = 2;
  enc.face.max_block_log2 = std::uint8_t(settings.max_block_log2);
  enc.face.blocks.reserve(all.size());
  for (const PrioritisedBlock& pb : all) enc.face.blocks.push_back(pb.block);
  return enc;
}

}  // namespace mm::enc
