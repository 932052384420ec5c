#include "mm/analysis/splat.h"

#include <cstring>

namespace mm::analysis {

void splat_nearest(core::Canvas& canvas, int s, int x, int y, const std::uint8_t* rgb, std::uint16_t label) {
  const core::LayerPointers l = canvas.pointers(s);
  const std::size_t i = l.at(x, y);
  if (l.covered[i] && l.label[i] >= label) return;
  std::memcpy(&l.rgb[i * 3], rgb, 3);
  l.label[i] = label;
  l.covered[i] = 1;
}

}  // namespace mm::analysis
