#include "mm/scene/render.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <vector>

#include "museum.h"
#include "textures.h"

namespace mm::scene {
namespace {

// Diffuse shading only: view-independent, so a surface point has the same
// colour in every frame, which is what makes view interpolation exact.
glm::dvec3 shade(const Hit& hit) {
  static const glm::dvec3 sun = glm::normalize(glm::dvec3(0.35, 0.85, 0.4));
  static const glm::dvec3 fill = glm::normalize(glm::dvec3(-0.6, 0.3, 0.5));
  const double lambert = std::max(0.0, glm::dot(hit.normal, sun));
  const double back = std::max(0.0, glm::dot(hit.normal, fill));
  return albedo(hit.material, hit.surface, hit.face) * (0.35 + 0.55 * lambert + 0.2 * back);
}

std::uint8_t to_byte(double v) {
  return std::uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}

void render_rows(const Camera& cam, const RenderSettings& s, int y0, int y1, RenderedFrame& out) {
  const Museum& scene = museum(s.open_sky);
  const glm::dvec3 eye(cam.cam_to_world[3]);
  const int k = s.supersample;
  for (int y = y0; y < y1; ++y) {
    for (int x = 0; x < s.width; ++x) {
      // Depth at the pixel centre. The ray direction has camera-space z = -1,
      // so the hit distance t is the planar depth.
      Hit centre;
      centre.t = std::numeric_limits<double>::infinity();
      const Ray centre_ray{eye, ray_direction(cam, x + 0.5, y + 0.5)};
      const bool hit_centre =
          s.sprite ? trace_sprite(scene, centre_ray, centre) : trace(scene, centre_ray, centre);
      out.depth.at(x, y) = hit_centre ? float(centre.t) : kSkyDepth;
      glm::dvec3 sum(0);
      if (s.sprite) {
        // Alpha from the centre sample, as depth; colour from the samples
        // that hit the object.
        const std::size_t i = std::size_t(y) * std::size_t(s.width) + std::size_t(x);
        out.alpha[i] = hit_centre ? 255 : 0;
        int hits = 0;
        for (int j = 0; j < k && hit_centre; ++j)
          for (int i2 = 0; i2 < k; ++i2) {
            Hit h;
            h.t = std::numeric_limits<double>::infinity();
            const double u = k == 1 ? x + 0.5 : x + (i2 + 0.5) / k, v = k == 1 ? y + 0.5 : y + (j + 0.5) / k;
            if (trace_sprite(scene, {eye, ray_direction(cam, u, v)}, h)) {
              sum += shade(h);
              ++hits;
            }
          }
        if (hits > 0) sum /= double(hits);
      } else if (k == 1) {
        sum = hit_centre ? shade(centre) : sky_colour(ray_direction(cam, x + 0.5, y + 0.5));
      } else {
        for (int j = 0; j < k; ++j) {
          for (int i = 0; i < k; ++i) {
            Hit h;
            h.t = std::numeric_limits<double>::infinity();
            const double u = x + (i + 0.5) / k, v = y + (j + 0.5) / k;
            const glm::dvec3 dir = ray_direction(cam, u, v);
            sum += trace(scene, {eye, dir}, h) ? shade(h) : sky_colour(dir);
          }
        }
        sum /= double(k * k);
      }
      std::uint8_t* px = out.color.at(x, y);
      px[0] = to_byte(sum.r);
      px[1] = to_byte(sum.g);
      px[2] = to_byte(sum.b);
    }
  }
}

}  // namespace

RenderedFrame render_museum(const Camera& camera, const RenderSettings& settings) {
  if (settings.width < 1 || settings.height < 1 || settings.supersample < 1)
    throw std::invalid_argument("render_museum: size and supersample must be positive");
  RenderedFrame out{
      RgbImage(settings.width, settings.height), DepthImage(settings.width, settings.height), {}};
  if (settings.sprite) out.alpha.assign(std::size_t(settings.width) * std::size_t(settings.height), 0);
  int threads = settings.threads > 0 ? settings.threads : int(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, settings.height);
  // Interleaved bands of rows balance the load (the floor is cheaper than objects).
  const int band = 8;
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      for (int y0 = t * band; y0 < settings.height; y0 += threads * band)
        render_rows(camera, settings, y0, std::min(y0 + band, settings.height), out);
    });
  }
  for (std::thread& th : pool) th.join();
  return out;
}

}  // namespace mm::scene
