#include "missing_pixels.h"

#include <cstdlib>

namespace mm::enc {

MissingPixels missing_pixels(const core::SynthesisStats& stats, const core::SynthesisScratch& scratch,
                             int levels) {
  const core::Canvas& canvas = scratch.canvas;
  MissingPixels m;
  m.reasons.assign(std::size_t(canvas.width()) * std::size_t(canvas.height()), 0);
  if (stats.copied || canvas.sources() < 2) return m;
  const core::Layer &a = canvas.layer(0), &b = canvas.layer(1);
  for (std::size_t p = 0; p < m.reasons.size(); ++p) {
    std::uint8_t reasons = 0;
    if (!a.covered[p] && !b.covered[p]) {
      reasons = MissingPixels::kHole;
    } else if (a.covered[p] && b.covered[p]) {
      for (int c = 0; c < 3; ++c)
        if (std::abs(int(a.rgb[3 * p + c]) - int(b.rgb[3 * p + c])) > levels)
          reasons = MissingPixels::kDisagree;
    }
    m.reasons[p] = reasons;
    m.holes += reasons == MissingPixels::kHole;
    m.disagree += reasons == MissingPixels::kDisagree;
  }
  m.total = m.holes + m.disagree;
  return m;
}

}  // namespace mm::enc
