#include "mm/scene/render.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <limits>
#include <span>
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

// RenderSettings::glossy: the diffuse colour plus, on spheres, a white
// Blinn-Phong highlight from the sun; `dir` is the ray's direction (from the
// eye), so the highlight moves with the viewpoint.
glm::dvec3 shade(const Hit& hit, const glm::dvec3& dir, bool glossy) {
  if (!glossy || !hit.sphere) return shade(hit);
  static const glm::dvec3 sun = glm::normalize(glm::dvec3(0.35, 0.85, 0.4));
  const glm::dvec3 half = glm::normalize(sun - glm::normalize(dir));
  const double n_dot_h = std::max(0.0, glm::dot(hit.normal, half));
  const double lit = glm::dot(hit.normal, sun) > 0 ? 1.0 : 0.0;
  return shade(hit) + glm::dvec3(0.7 * lit * std::pow(n_dot_h, 40.0));
}

std::uint8_t to_byte(double v) {
  return std::uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}

// The depth ray through pixel (x, y)'s centre: its hit and planar depth. The
// ray direction has camera-space z = -1, so the hit distance t is the planar
// depth. The full render and the depth-only pass both take depth from here.
struct CentreSample {
  Ray ray;
  Hit hit;
  bool hit_any = false;
  float depth = kSkyDepth;
};
CentreSample trace_centre(const Museum& scene, const Camera& cam, const glm::dvec3& eye, bool sprite, int x,
                          int y) {
  CentreSample c{{eye, ray_direction(cam, x + 0.5, y + 0.5)}, {}, false, kSkyDepth};
  c.hit.t = std::numeric_limits<double>::infinity();
  c.hit_any = sprite ? trace_sprite(scene, c.ray, c.hit) : trace(scene, c.ray, c.hit);
  if (c.hit_any) c.depth = float(c.hit.t);
  return c;
}

// `mask`: empty (every pixel) or width * height bytes, nonzero = render.
// Returns the primary rays cast.
std::uint64_t render_rows(const Camera& cam, const RenderSettings& s, std::span<const std::uint8_t> mask,
                          int y0, int y1, RenderedFrame& out) {
  const Museum& scene = museum(s.open_sky);
  const glm::dvec3 eye(cam.cam_to_world[3]);
  const int k = s.supersample;
  const bool masked = !mask.empty();
  std::uint64_t rays = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const std::size_t pixel = std::size_t(y) * std::size_t(s.width) + std::size_t(x);
      if (masked && mask[pixel] == 0) {
        // Not asked for: transparent, no ray.
        out.depth.at(x, y) = kSkyDepth;
        std::uint8_t* px = out.color.at(x, y);
        px[0] = px[1] = px[2] = 0;
        out.alpha[pixel] = 0;
        continue;
      }
      // Depth at the pixel centre.
      const CentreSample c = trace_centre(scene, cam, eye, s.sprite, x, y);
      const Hit& centre = c.hit;
      const Ray& centre_ray = c.ray;
      const bool hit_centre = c.hit_any;
      ++rays;
      out.depth.at(x, y) = c.depth;
      if (masked && !s.sprite) out.alpha[pixel] = 255;
      glm::dvec3 sum(0);
      if (s.sprite) {
        // Alpha from the centre sample, as depth; colour from the samples
        // that hit the object.
        out.alpha[pixel] = hit_centre ? 255 : 0;
        int hits = 0;
        for (int j = 0; j < k && hit_centre; ++j)
          for (int i2 = 0; i2 < k; ++i2) {
            Hit h;
            h.t = std::numeric_limits<double>::infinity();
            const double u = k == 1 ? x + 0.5 : x + (i2 + 0.5) / k, v = k == 1 ? y + 0.5 : y + (j + 0.5) / k;
            const glm::dvec3 dir = ray_direction(cam, u, v);
            ++rays;
            if (trace_sprite(scene, {eye, dir}, h)) {
              sum += shade(h, dir, s.glossy);
              ++hits;
            }
          }
        if (hits > 0) sum /= double(hits);
      } else if (k == 1) {
        sum = hit_centre ? shade(centre, centre_ray.dir, s.glossy) : sky_colour(centre_ray.dir);
      } else {
        for (int j = 0; j < k; ++j) {
          for (int i = 0; i < k; ++i) {
            const double u = x + (i + 0.5) / k, v = y + (j + 0.5) / k;
            const glm::dvec3 dir = ray_direction(cam, u, v);
            if (k % 2 == 1 && 2 * i + 1 == k && 2 * j + 1 == k) {
              // The middle sample of an odd K is the centre ray (u = x + 0.5
              // exactly): the same hit, not cast again.
              sum += hit_centre ? shade(centre, dir, s.glossy) : sky_colour(dir);
              continue;
            }
            Hit h;
            h.t = std::numeric_limits<double>::infinity();
            ++rays;
            sum += trace(scene, {eye, dir}, h) ? shade(h, dir, s.glossy) : sky_colour(dir);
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
  return rays;
}

// Depth only: the centre ray of every pixel in rows [y0, y1), no shading.
std::uint64_t depth_rows(const Camera& cam, const RenderSettings& s, int y0, int y1, RenderedFrame& out) {
  const Museum& scene = museum(s.open_sky);
  const glm::dvec3 eye(cam.cam_to_world[3]);
  std::uint64_t rays = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < s.width; ++x) {
      const CentreSample c = trace_centre(scene, cam, eye, s.sprite, x, y);
      ++rays;
      out.depth.at(x, y) = c.depth;
      if (s.sprite) out.alpha[std::size_t(y) * std::size_t(s.width) + std::size_t(x)] = c.hit_any ? 255 : 0;
    }
  return rays;
}

// Runs rows(y0, y1) over the frame on the settings' threads; the rays cast.
template <class Rows>
std::uint64_t run_rows(const RenderSettings& settings, const Rows& rows) {
  int threads = settings.threads > 0 ? settings.threads : int(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, settings.height);
  // Interleaved bands of rows balance the load (the floor is cheaper than objects).
  const int band = 8;
  std::vector<std::thread> pool;
  std::vector<std::uint64_t> rays(std::size_t(threads), 0);
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      for (int y0 = t * band; y0 < settings.height; y0 += threads * band)
        rays[std::size_t(t)] += rows(y0, std::min(y0 + band, settings.height));
    });
  }
  for (std::thread& th : pool) th.join();
  std::uint64_t total = 0;
  for (std::uint64_t r : rays) total += r;
  return total;
}

void check_settings(const RenderSettings& settings) {
  if (settings.width < 1 || settings.height < 1 || settings.supersample < 1)
    throw std::invalid_argument("render_museum: size and supersample must be positive");
}

RenderedFrame render(const Camera& camera, const RenderSettings& settings, std::span<const std::uint8_t> mask) {
  check_settings(settings);
  const std::size_t pixels = std::size_t(settings.width) * std::size_t(settings.height);
  if (!mask.empty() && mask.size() != pixels)
    throw std::invalid_argument("render_museum: the mask must have width * height bytes");
  RenderedFrame out{
      RgbImage(settings.width, settings.height), DepthImage(settings.width, settings.height), {}};
  if (settings.sprite || !mask.empty()) out.alpha.assign(pixels, 0);
  out.rays =
      run_rows(settings, [&](int y0, int y1) { return render_rows(camera, settings, mask, y0, y1, out); });
  return out;
}

}  // namespace

RenderedFrame render_museum(const Camera& camera, const RenderSettings& settings) {
  return render(camera, settings, {});
}

RenderedFrame render_museum(const Camera& camera, const RenderSettings& settings,
                            std::span<const std::uint8_t> mask) {
  if (mask.empty())  // an empty mask is no pixel, not every pixel
    return render(camera, settings,
                  std::vector<std::uint8_t>(std::size_t(std::max(settings.width, 0)) *
                                            std::size_t(std::max(settings.height, 0)), 0));
  return render(camera, settings, mask);
}

RenderedFrame render_museum_depth(const Camera& camera, const RenderSettings& settings) {
  check_settings(settings);
  RenderedFrame out{RgbImage(), DepthImage(settings.width, settings.height), {}};
  if (settings.sprite) out.alpha.assign(std::size_t(settings.width) * std::size_t(settings.height), 0);
  out.rays = run_rows(settings, [&](int y0, int y1) { return depth_rows(camera, settings, y0, y1, out); });
  return out;
}

std::vector<SphereShape> museum_spheres() {
  std::vector<SphereShape> out;
  for (const Sphere& s : museum().spheres) out.push_back({s.center, s.radius});
  return out;
}

}  // namespace mm::scene
