#include "missing_pixels.h"

#include <cstdlib>

#include "inbetween_synthesis.h"
#include "mm/encoder/render_planner.h"

namespace mm::enc {
namespace {

void count(MissingPixels& m) {
  m.holes = m.disagree = m.unseen = m.total = 0;
  for (std::uint8_t r : m.reasons) {
    m.holes += (r & MissingPixels::kHole) != 0;
    m.disagree += (r & MissingPixels::kDisagree) != 0;
    m.unseen += (r & MissingPixels::kUnseen) != 0;
    m.total += r != 0;
  }
}

// The depths of the keyframes of the arc being reported, loaded once per arc.
class ArcDepths {
 public:
  ArcDepths(const FrameSource& source, const KeyframePlan& plan) : source_(source), plan_(plan) {}
  // The keyframes around in-between `f`, as views of their surfaces.
  std::vector<DepthView> around(std::size_t f) {
    std::size_t k = 0;
    while (plan_.keys[k + 1] < f) ++k;
    if (k != arc_) {
      arc_ = k;
      RgbImage color;
      for (int s = 0; s < 2; ++s) source_.load(plan_.keys[k + std::size_t(s)], color, depth_[s]);
    }
    return {{&depth_[0], source_.camera(plan_.keys[k])}, {&depth_[1], source_.camera(plan_.keys[k + 1])}};
  }

 private:
  const FrameSource& source_;
  const KeyframePlan& plan_;
  std::size_t arc_ = std::size_t(-1);
  DepthImage depth_[2];
};

}  // namespace

MissingPixels missing_pixels(const core::SynthesisStats& stats, const core::SynthesisScratch& scratch,
                             int levels) {
  const core::Canvas& canvas = scratch.canvas;
  MissingPixels m;
  m.reasons.assign(std::size_t(canvas.width()) * std::size_t(canvas.height()), 0);
  if (stats.copied || canvas.sources() < 2) return m;
  const core::Layer &a = canvas.layer(0), &b = canvas.layer(1);
  for (std::size_t p = 0; p < m.reasons.size(); ++p) {
    if (!a.covered[p] && !b.covered[p]) {
      m.reasons[p] = MissingPixels::kHole;
    } else if (a.covered[p] && b.covered[p]) {
      for (int c = 0; c < 3; ++c)
        if (std::abs(int(a.rgb[3 * p + c]) - int(b.rgb[3 * p + c])) > levels)
          m.reasons[p] = MissingPixels::kDisagree;
    }
  }
  count(m);
  return m;
}

void report_missing_pixels(const FrameSource& source, const SequenceSettings& settings,
                           const KeyframePlan& plan, const std::vector<EncodedKeyframe>& coded,
                           const std::vector<bs::NodeGeometry>& geometry, SequenceStats& stats) {
  stats.missing_pixels = 0;
  ArcDepths keys(source, plan);
  DepthImage depth;
  std::vector<std::uint8_t> unseen;
  synthesize_inbetweens(
      source, settings, plan, coded, geometry,
      [&](std::size_t f, RgbImage&, const core::SynthesisStats& st, const core::SynthesisScratch& scratch) {
        if (is_rendered(source, f)) return;
        MissingPixels m = missing_pixels(st, scratch, settings.disagreement_levels);
        if (source.depth_only && source.depth_only(f, depth)) {
          unseen_pixels(&depth, source.camera(f), source.width, source.height, keys.around(f), {}, unseen);
          for (std::size_t p = 0; p < unseen.size(); ++p)
            if (unseen[p]) m.reasons[p] |= MissingPixels::kUnseen;
          count(m);
        }
        stats.missing_pixels += m.total;
        settings.on_missing_pixels(f, m);
      });
}

}  // namespace mm::enc
