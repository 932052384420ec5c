// Renders the museum through a pinhole camera by ray casting: one sample per
// pixel at the pixel centre (point-sampled, as the paper's section 3.3 asks of
// sources), or K x K box-filtered samples for anti-aliased colour.
#pragma once

#include <cstdint>
#include <vector>

#include "mm/common/camera.h"
#include "mm/common/image.h"

namespace mm::scene {

struct RenderSettings {
  int width = 640;
  int height = 360;
  int supersample = 1;    // K: K x K colour samples per pixel; depth is always at the centre
  int threads = 0;        // 0: one per hardware thread
  bool open_sky = false;  // no ceiling: sky at infinity (depth +inf) above the walls
  // A sprite (paper 4.4): only the checker ball on its pedestal, nothing
  // around it: alpha 255 where the pixel centre's ray hits it, else 0 (colour
  // 0, depth +inf).
  bool sprite = false;
};

struct RenderedFrame {
  RgbImage color;
  DepthImage depth;                 // planar depth in metres
  std::vector<std::uint8_t> alpha;  // sprite only: width * height, 0 or 255
};

// Deterministic: the same camera and settings give the same bytes whatever
// the thread count.
RenderedFrame render_museum(const Camera& camera, const RenderSettings& settings);

}  // namespace mm::scene
