#include "textures.h"

#include <cmath>
#include <cstdint>

namespace mm::scene {
namespace {

std::uint32_t hash3(std::int64_t x, std::int64_t y, std::uint32_t seed) {
  // A small avalanche hash (after the "lowbias32" constants): integers in,
  // well-mixed bits out, no floating point involved.
  std::uint32_t h = std::uint32_t(x) * 0x9E3779B1u ^ std::uint32_t(y) * 0x85EBCA77u ^ seed * 0xC2B2AE3Du;
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

double unit(std::uint32_t h) {
  return double(h >> 8) / double(1u << 24);
}

// Smooth value noise with one lattice cell per unit.
double value_noise(glm::dvec2 p, std::uint32_t seed) {
  const double fx = std::floor(p.x), fy = std::floor(p.y);
  const auto ix = std::int64_t(fx), iy = std::int64_t(fy);
  const double tx = p.x - fx, ty = p.y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = unit(hash3(ix, iy, seed)), b = unit(hash3(ix + 1, iy, seed));
  const double c = unit(hash3(ix, iy + 1, seed)), d = unit(hash3(ix + 1, iy + 1, seed));
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

double fbm(glm::dvec2 p, int octaves, std::uint32_t seed) {
  double sum = 0, amp = 0.5, norm = 0;
  for (int i = 0; i < octaves; ++i) {
    sum += amp * value_noise(p, seed + std::uint32_t(i));
    norm += amp;
    p *= 2.03;
    amp *= 0.5;
  }
  return sum / norm;
}

glm::dvec3 mix(glm::dvec3 a, glm::dvec3 b, double t) {
  return a + (b - a) * t;
}

double fract(double x) {
  return x - std::floor(x);
}

glm::dvec3 floor_tiles(glm::dvec2 p) {
  const double tile = 0.6, grout = 0.008;
  const double gx = fract(p.x / tile) * tile, gy = fract(p.y / tile) * tile;
  if (gx < grout || gy < grout) return {0.25, 0.24, 0.22};
  const auto ix = std::int64_t(std::floor(p.x / tile)), iy = std::int64_t(std::floor(p.y / tile));
  const bool dark = ((ix + iy) & 1) != 0;
  const double veins = 0.5 + 0.5 * std::sin(p.x * 9.0 + p.y * 4.0 + 7.0 * fbm(p * 6.0, 4, 11));
  const glm::dvec3 base = dark ? glm::dvec3(0.30, 0.22, 0.18) : glm::dvec3(0.85, 0.80, 0.70);
  const glm::dvec3 vein = dark ? glm::dvec3(0.55, 0.45, 0.35) : glm::dvec3(0.55, 0.52, 0.50);
  return mix(base, vein, std::pow(veins, 6.0)) * (0.9 + 0.2 * fbm(p * 40.0, 2, 5));
}

glm::dvec3 bricks(glm::dvec2 p) {
  const double course = 0.15, length = 0.4, mortar = 0.012;
  const double row = std::floor(p.y / course);
  const double shifted = p.x + (std::fmod(std::abs(row), 2.0) == 1.0 ? length / 2 : 0.0);
  const double bx = fract(shifted / length) * length, by = fract(p.y / course) * course;
  if (bx < mortar || by < mortar) return glm::dvec3(0.78, 0.76, 0.70) * (0.9 + 0.2 * fbm(p * 80.0, 2, 3));
  const std::uint32_t h = hash3(std::int64_t(std::floor(shifted / length)), std::int64_t(row), 7);
  const glm::dvec3 base = mix({0.55, 0.25, 0.18}, {0.70, 0.40, 0.28}, unit(h));
  return base * (0.8 + 0.4 * fbm(p * 30.0, 3, 9));
}

glm::dvec3 painting(glm::dvec2 p, std::uint32_t seed) {
  const double n1 = fbm(p * 5.0, 5, seed), n2 = fbm(p * 9.0 + 3.0, 4, seed + 17);
  const glm::dvec3 a(0.9, 0.7, 0.2), b(0.1, 0.3, 0.7), c(0.8, 0.15, 0.2);
  return mix(mix(a, b, n1), c, n2 * n2);
}

glm::dvec3 gallery_wall(glm::dvec2 p) {
  // Three framed paintings on plaster.
  struct Frame {
    double x0, y0, x1, y1;
    std::uint32_t seed;
  };
  static const Frame frames[] = {
      {-3.8, 1.0, -2.2, 2.3, 21}, {-1.0, 0.9, 1.2, 2.6, 33}, {2.4, 1.2, 3.6, 2.2, 45}};
  for (const Frame& f : frames) {
    if (p.x < f.x0 || p.x > f.x1 || p.y < f.y0 || p.y > f.y1) continue;
    const double border = 0.06;
    if (p.x < f.x0 + border || p.x > f.x1 - border || p.y < f.y0 + border || p.y > f.y1 - border)
      return glm::dvec3(0.55, 0.42, 0.12) * (0.8 + 0.3 * fbm(p * 50.0, 2, 2));
    return painting(p, f.seed);
  }
  return glm::dvec3(0.82, 0.80, 0.74) * (0.85 + 0.25 * fbm(p * 20.0, 4, 4));
}

glm::dvec3 ceiling(glm::dvec2 p) {
  const double gx = fract(p.x), gy = fract(p.y);
  if (gx < 0.03 || gy < 0.03) return {0.45, 0.45, 0.48};
  return glm::dvec3(0.9, 0.9, 0.88) * (0.9 + 0.15 * fbm(p * 15.0, 3, 8));
}

glm::dvec3 wood(glm::dvec2 p, int face) {
  const double rings = fract(std::hypot(p.x - 0.3 * face, p.y * 0.2) * 14.0 + 3.0 * fbm(p * 4.0, 3, 13));
  return mix({0.45, 0.28, 0.12}, {0.65, 0.45, 0.25}, rings) * (0.9 + 0.2 * fbm(p * 60.0, 2, 6));
}

glm::dvec3 marble(glm::dvec2 p) {
  const double v = 0.5 + 0.5 * std::sin(p.y * 6.0 + 10.0 * fbm(p * 3.0, 5, 19));
  return mix({0.20, 0.45, 0.35}, {0.85, 0.90, 0.85}, v);
}

glm::dvec3 checker_ball(glm::dvec2 p) {
  const auto ix = std::int64_t(std::floor(p.x / 0.1)), iy = std::int64_t(std::floor(p.y / 0.1));
  const glm::dvec3 c = ((ix + iy) & 1) ? glm::dvec3(0.9, 0.85, 0.2) : glm::dvec3(0.15, 0.2, 0.6);
  return c * (0.85 + 0.3 * fbm(p * 25.0, 2, 14));
}

glm::dvec3 vase(glm::dvec2 p) {
  const double stripes = 0.5 + 0.5 * std::sin(p.y * 40.0 + 2.0 * std::sin(p.x * 30.0));
  return mix({0.05, 0.15, 0.45}, {0.75, 0.8, 0.9}, stripes);
}

}  // namespace

glm::dvec3 albedo(int material, glm::dvec2 surface, int face) {
  switch (material) {
    case kFloorTiles: return floor_tiles(surface);
    case kBrickWall: return bricks(surface);
    case kGalleryWall: return gallery_wall(surface);
    case kCeiling: return ceiling(surface);
    case kWoodPedestal: return wood(surface, face);
    case kMarble: return marble(surface);
    case kCheckerBall: return checker_ball(surface);
    case kBrass: return {0.85, 0.65, 0.2};
    case kRedRope: return {0.7, 0.05, 0.08};
    case kBlueVase: return vase(surface);
  }
  return {1, 0, 1};
}

}  // namespace mm::scene
