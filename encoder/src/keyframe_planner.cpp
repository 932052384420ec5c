#include "keyframe_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "mm/analysis/metrics.h"
#include "mm/bitstream/block_list.h"
#include "mm/core/synthesize.h"

namespace mm::enc {
namespace {

struct Loaded {
  RgbImage color;
  DepthImage depth;
};

// Frames are read once and kept until the search has passed them.
class FrameCache {
 public:
  explicit FrameCache(const FrameSource& s) : source_(s) {}
  void forget_before(std::size_t i) { frames_.erase(frames_.begin(), frames_.lower_bound(i)); }
  const Loaded& get(std::size_t i) {
    auto it = frames_.find(i);
    if (it != frames_.end()) return it->second;
    Loaded& l = frames_[i];
    source_.load(i, l.color, l.depth);
    return l;
  }

 private:
  const FrameSource& source_;
  std::map<std::size_t, Loaded> frames_;
};

ArcEncoding encode_between(FrameCache& cache, const FrameSource& source, std::size_t a, std::size_t b,
                           const SequenceSettings& settings) {
  std::vector<Camera> between;
  for (std::size_t f = a + 1; f < b; ++f) between.push_back(source.camera(f));
  const Loaded& la = cache.get(a);
  const Loaded& lb = cache.get(b);
  return encode_arc({&la.color, &la.depth, source.camera(a)}, {&lb.color, &lb.depth, source.camera(b)},
                    between, settings.arc);
}

struct ArcQuality {
  double worst_psnr = std::numeric_limits<double>::infinity();
  double worst_holes = 0;  // fraction of a frame no block reached, before the fill
  double sse = 0;          // summed over the in-betweens and R, G, B
};

// How the in-betweens of an arc come out, decoded as a decoder would.
ArcQuality judge(FrameCache& cache, const ArcEncoding& arc, std::size_t a, std::size_t b,
                 const SequenceSettings& settings) {
  const RgbImage* sources[2] = {&cache.get(a).color, &cache.get(b).color};
  core::SynthesisScratch scratch;
  core::SynthesisOptions options;
  options.resampling = settings.bilinear ? core::Resampling::bilinear : core::Resampling::nearest;
  options.fill = !settings.alpha;  // a sprite's decoder fills nothing: holes stay black, as the truth is
  ArcQuality q;
  RgbImage out;
  for (std::size_t f = a + 1; f < b; ++f) {
    const std::size_t k = f - a - 1;
    const auto* exact = arc.face.motion_model == 1 ? &arc.projective[k] : nullptr;
    const core::SynthesisStats st = core::synthesize(
        arc.face, sources, core::face_params(arc.face, arc.t[k], exact), options, scratch, out);
    const analysis::Psnr p = analysis::psnr(out, cache.get(f).color);
    q.worst_psnr = std::min(q.worst_psnr, p.rgb);
    q.sse += p.mse_rgb * 3.0 * double(p.pixels);
    std::size_t holes = st.uncovered, area = out.pixels.size() / 3;
    if (settings.alpha) {
      // A sprite: the share of the object no block reached (the rest of the
      // frame is meant to stay uncovered).
      holes = area = 0;
      const std::vector<float>& depth = cache.get(f).depth.values;
      const std::vector<std::uint8_t>& covered = scratch.canvas.coverage();
      for (std::size_t i = 0; i < depth.size(); ++i) {
        const bool object = !is_transparent(depth[i]);
        area += object;
        holes += object && !st.copied && !covered[i];
      }
    }
    q.worst_holes = std::max(q.worst_holes, double(holes) / double(std::max<std::size_t>(area, 1)));
  }
  return q;
}

// Holes the shortest arc already has count as untrackable pixels, not as
// content the arc lacks, up to this share of the frame; beyond it they are
// motion too fast for even two frames, where a keyframe per frame is right.
constexpr double kMostStructuralHoles = 0.05;

// How much error an arc may add to the shortest arc's, as a share of the
// PSNR target's error. Measured at 640x360, supersample 3, 48 frames, against
// the planner without this rule: BD-rate -18.7 % on pan and -14.3 % on walk,
// every frame within 2.3 dB of the mean at quality 80. The whole target's
// error saved more (pan -29 %) but left keyframes 4.3 dB above the
// in-betweens there.
constexpr double kExcessShare = 0.5;

// The mean squared error (per sample, 8-bit) of a PSNR.
double mse_of(double psnr) {
  return 255.0 * 255.0 / std::pow(10.0, psnr / 10.0);
}

bool still_from(const FrameSource& source, std::size_t k) {
  const Camera& c = source.camera(k);
  for (std::size_t f = k + 1; f < source.frame_count; ++f) {
    const Camera o = source.camera(f);
    if (o.cam_to_world != c.cam_to_world || o.k.fx != c.k.fx || o.k.fy != c.k.fy || o.k.cx != c.k.cx ||
        o.k.cy != c.k.cy)
      return false;
  }
  return true;
}

// The walk both searching planners share: from each keyframe k, `next_arc`
// picks the next keyframe (after k, at most `last`) and returns it with its
// arc; the walk stops at the last frame, or where the camera stays still to
// the end (the rest is copies of the last keyframe).
template <class NextArc>
KeyframePlan walk_keyframes(const FrameSource& source, const std::function<void(std::size_t)>& progress,
                            NextArc&& next_arc) {
  KeyframePlan plan;
  FrameCache cache(source);
  const std::size_t last = source.frame_count - 1;
  std::size_t k = 0;
  plan.keys.push_back(0);
  while (k < last) {
    if (still_from(source, k)) {
      plan.still_tail = true;
      break;
    }
    ArcEncoding arc;
    k = next_arc(cache, plan, k, last, arc);
    plan.keys.push_back(k);
    plan.arcs.push_back(std::move(arc));
    cache.forget_before(k);
    if (progress) progress(k);
  }
  return plan;
}

}  // namespace

KeyframePlan plan_listed(const FrameSource& source, const SequenceSettings& settings,
                         const std::vector<std::size_t>& keys) {
  KeyframePlan plan;
  plan.keys = keys;
  FrameCache cache(source);
  for (std::size_t i = 0; i + 1 < plan.keys.size(); ++i)
    plan.arcs.push_back(encode_between(cache, source, plan.keys[i], plan.keys[i + 1], settings));
  plan.arcs_tried = plan.arcs.size();
  return plan;
}

KeyframePlan plan_rate_distortion(const FrameSource& source, const SequenceSettings& settings,
                                  const KeyframePrice& price,
                                  const std::function<void(std::size_t)>& progress) {
  const double pixels = double(source.width) * double(source.height);
  // What the next keyframe costs and still misses by, per the first one.
  const double key_cost = price.bits_per_px * pixels + price.sse_per_px * pixels / price.lambda;
  return walk_keyframes(
      source, progress,
      [&](FrameCache& cache, KeyframePlan& plan, std::size_t k, std::size_t last, ArcEncoding& best_arc) {
        // The cost per frame of an arc of length L: the next keyframe's bits,
        // the block list's bits and the in-betweens' squared error in bits at
        // the exchange rate lambda, over the L frames it covers. Lengths 1, 2,
        // 4, ... are tried while the cost per frame keeps falling.
        const std::size_t limit = std::min(last, k + std::size_t(std::max(1, settings.max_keyint)));
        double best_cost = std::numeric_limits<double>::infinity();
        std::size_t best = k + 1;
        for (std::size_t step = 1;; step *= 2) {
          const std::size_t j = std::min(limit, k + step);
          ArcEncoding arc = encode_between(cache, source, k, j, settings);
          ++plan.arcs_tried;
          double cost = key_cost;
          if (j > k + 1) {
            const ArcQuality q = judge(cache, arc, k, j, settings);
            const double map_bits = 8.0 * double(bs::write_block_list(arc.face, std::uint32_t(source.width),
                                                                      std::uint32_t(source.height), 3)
                                                     .size());
            cost += map_bits + q.sse / price.lambda;
          }
          cost /= double(j - k);
          if (cost < best_cost) {
            best_cost = cost;
            best = j;
            best_arc = std::move(arc);
          } else {
            break;
          }
          if (j == limit) break;
        }
        return best;
      });
}

KeyframePlan plan_adaptive(const FrameSource& source, const SequenceSettings& settings,
                           const std::function<void(std::size_t)>& progress) {
  return walk_keyframes(
      source, progress,
      [&](FrameCache& cache, KeyframePlan& plan, std::size_t k, std::size_t last, ArcEncoding& good_arc) {
        // Longest acceptable arc from k: double while it holds, then bisect. An
        // arc is acceptable if its worst in-between meets the PSNR target, or,
        // where the scene keeps interpolation below that (fine point-sampled
        // texture, render noise), if it misses little more of its in-betweens
        // than the shortest arc does (holes that grow with the arc, which only a
        // keyframe can fill) and it stays within psnr_drop of the shortest arc.
        // Holes the shortest arc has already (pixels no block can track, such as
        // anti-aliased silhouettes against the sky) are no reason for a keyframe.
        //
        // Render noise (a path tracer's) caps every in-between, the shortest
        // arc's too, near the noise floor, and the floor's error is no reason
        // for a keyframe: an arc is then also acceptable if its worst
        // in-between's error beyond the shortest arc's (what interpolation
        // adds to what the keyframes themselves reach) stays within
        // kExcessShare of the PSNR target's error. Holes the arc adds count
        // there as the error they make, so this needs no hole limit.
        double floor_psnr = -std::numeric_limits<double>::infinity();
        double floor_holes = 0;
        double floor_mse = std::numeric_limits<double>::infinity();
        const double excess_mse = kExcessShare * mse_of(settings.psnr_target);
        auto fits = [&](std::size_t j, ArcEncoding& arc) {
          ++plan.arcs_tried;
          arc = encode_between(cache, source, k, j, settings);
          if (j == k + 1) return true;
          const ArcQuality q = judge(cache, arc, k, j, settings);
          return q.worst_psnr >= settings.psnr_target ||
                 (q.worst_holes <= floor_holes + settings.hole_limit && q.worst_psnr >= floor_psnr) ||
                 mse_of(q.worst_psnr) - floor_mse <= excess_mse;
        };
        const std::size_t limit = std::min(last, k + std::size_t(std::max(1, settings.max_keyint)));
        std::size_t good = k + 1, bad = limit + 1;
        ArcEncoding trial;
        fits(good, good_arc);
        if (good < limit) {
          trial = encode_between(cache, source, k, k + 2, settings);
          ++plan.arcs_tried;
          const ArcQuality shortest = judge(cache, trial, k, k + 2, settings);
          floor_psnr = shortest.worst_psnr - settings.psnr_drop;
          floor_holes = std::min(shortest.worst_holes, kMostStructuralHoles);
          floor_mse = mse_of(shortest.worst_psnr);
        }
        for (std::size_t step = 2; good < limit; step *= 2) {
          const std::size_t j = std::min(limit, k + step);
          if (!fits(j, trial)) {
            bad = j;
            break;
          }
          good = j;
          good_arc = std::move(trial);
        }
        while (bad - good > 1) {
          const std::size_t j = good + (bad - good) / 2;
          if (fits(j, trial)) {
            good = j;
            good_arc = std::move(trial);
          } else {
            bad = j;
          }
        }
        return good;
      });
}

}  // namespace mm::enc
