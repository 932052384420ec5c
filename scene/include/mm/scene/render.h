// Renders the museum through a pinhole camera by ray casting: one sample per
// pixel at the pixel centre (point-sampled, as the paper's section 3.3 asks of
// sources), or K x K box-filtered samples for anti-aliased colour.
#pragma once

#include <cstdint>
#include <span>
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
  // A view-dependent material (issue 18): a white Blinn-Phong highlight from
  // the sun on the spheres, so a point's colour depends on where it is seen
  // from. Off: diffuse only, byte-identical to the renderer without it. Depth
  // and every other surface are unchanged.
  bool glossy = false;
};

struct RenderedFrame {
  RgbImage color;
  DepthImage depth;                 // planar depth in metres
  std::vector<std::uint8_t> alpha;  // sprite or masked: width * height, 0 or 255
  // Primary rays cast (the depth ray at each pixel centre and the K x K
  // colour samples; for odd K the middle sample is the centre ray itself, so
  // K*K per pixel; for even K, K*K + 1).
  std::uint64_t rays = 0;
};

// Deterministic: the same camera and settings give the same bytes whatever
// the thread count.
RenderedFrame render_museum(const Camera& camera, const RenderSettings& settings);

// Renders only the pixels whose `mask` byte (width * height, row-major) is
// nonzero: there colour and depth are exactly those of the full render; every
// other pixel has colour 0, depth +inf and alpha 0, and casts no ray. `alpha`
// is always filled (255 where rendered and, for a sprite, the object is hit).
RenderedFrame render_museum(const Camera& camera, const RenderSettings& settings,
                            std::span<const std::uint8_t> mask);

// Depth only (issue 18's cheap pass, mmscene --depth-only): one primary ray
// per pixel at its centre and no shading, so `depth` is bit-identical to
// render_museum's for the same camera and settings (supersample and glossy do
// not change it; open_sky and sprite do) and `rays` is width * height.
// `color` is empty (0 x 0); `alpha` is filled for a sprite only, as
// render_museum fills it.
RenderedFrame render_museum_depth(const Camera& camera, const RenderSettings& settings);

// The spheres of the museum (the surfaces --glossy makes shiny), for tests
// that need to know which pixels see one.
struct SphereShape {
  glm::dvec3 center;
  double radius = 0;
};
std::vector<SphereShape> museum_spheres();

}  // namespace mm::scene
