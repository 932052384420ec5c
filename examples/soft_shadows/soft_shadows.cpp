// Soft shadows from a rectangular area light by shadow-map interpolation
// (paper 4.3, Figure 13). Shadow maps (depth seen from the light) are rendered
// at the light's four corners; the encoder builds morph maps between them (a
// 2 x 2 lattice: two three-source projective faces, as for Figure 10); the
// decoder's synthesis makes the shadow map of any point on the rectangle; each
// point light's shadow image (which receiver pixels of the eye's view it
// reaches) is computed with the shadow-buffer test, and the images of K points
// are averaged into the soft shadow. The same K points with *rendered* shadow
// maps give the reference; the four corners alone give the hard-ish baseline.
//
// Depth through an RGB codec. The decoder moves and blends RGB samples, so the
// depth must survive (a) being carried by moving blocks and (b) blends of two
// or three sources' samples of one surface (and, at silhouettes, of two
// surfaces). Two choices make that exact or graceful:
//  - Every light camera looks straight down and the lights differ only by a
//    translation in the plane of the rectangle, parallel to the image plane.
//    A point's planar depth (distance along the view axis) is then the same
//    from every light: the value a block carries is already the right depth
//    for the in-between light, with no correction (and the morph maps are
//    exact: the motion is linear in the light's position, paper 3.2).
//  - The depth is coded as a linear "thermometer" across the channels:
//    code = round(z / z_range * 765), R = min(code, 255), G = clamp(code - 255),
//    B = clamp(code - 510), and decoded as z = (R + G + B) / 765 * z_range.
//    R + G + B is linear in the channels, so any blend of samples decodes to
//    the blend of their depths (within rounding: 1.5 codes): same-surface
//    blends are exact, a silhouette blend gives a depth between the two. A
//    packed 24-bit fixed point code would turn such blends into garbage.
//  Nearest resampling (whole-pixel moves) keeps samples unfiltered.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "io/image_io.h"
#include "mm/bitstream/stream.h"
#include "mm/common/camera.h"
#include "mm/core/block_mover.h"
#include "mm/core/synthesize.h"
#include "mm/encoder/face_encoder.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr int kCodes = 765;

struct Options {
  int map_size = 256;
  int eye_width = 320, eye_height = 240;
  int lights = 100;                     // K point lights, stratified over the rectangle
  double light_w = 1.6, light_d = 1.0;  // the rectangle's extent along x and z (m)
  double threshold_px = 1.0;
  int threads = 1;
  std::string out_dir;
  // "nearest": each point light takes the shadow map of the nearest corner
  // instead of an interpolated one (what the bounds must catch).
  std::string maps = "interpolated";
  // Bounds for the test (negative: not checked).
  double max_mae = -1;              // interpolated vs rendered soft shadow
  double min_gain_vs_corners = -1;  // corners' MAE / interpolated MAE
};

// The scene: the museum, lit by a rectangle just under the ceiling.
const glm::dvec3 kLightCentre(-0.4, 3.3, -3.3);
constexpr double kLightFovDegrees = 110.0;
constexpr double kDepthRange = 3.4;  // every planar depth seen from the light is in [0, 3.3]

mm::Camera light_camera(const Options& o, double u, double v) {
  mm::Camera c;
  c.k.fx = c.k.fy = 0.5 * o.map_size / std::tan(kLightFovDegrees * std::numbers::pi / 360.0);
  c.k.cx = c.k.cy = 0.5 * o.map_size;
  const glm::dvec3 pos = kLightCentre + glm::dvec3((u - 0.5) * o.light_w, 0, (v - 0.5) * o.light_d);
  // Looking straight down: camera -Z = world -Y, camera +X = world +X, camera +Y = world -Z.
  c.cam_to_world =
      glm::dmat4(glm::dvec4(1, 0, 0, 0), glm::dvec4(0, 0, -1, 0), glm::dvec4(0, 1, 0, 0), glm::dvec4(pos, 1));
  return c;
}

mm::Camera eye_camera(const Options& o) {
  mm::Camera c;
  c.k = mm::scene::default_intrinsics(o.eye_width, o.eye_height);
  const glm::dvec3 eye(0.6, 2.3, 0.8), target(-0.5, 0.5, -3.4);
  const glm::dvec3 back = glm::normalize(eye - target);
  const glm::dvec3 right = glm::normalize(glm::cross(glm::dvec3(0, 1, 0), back));
  const glm::dvec3 up = glm::cross(back, right);
  c.cam_to_world =
      glm::dmat4(glm::dvec4(right, 0), glm::dvec4(up, 0), glm::dvec4(back, 0), glm::dvec4(eye, 1));
  return c;
}

mm::RgbImage encode_depth(const mm::DepthImage& d) {
  mm::RgbImage out(d.width, d.height);
  for (std::size_t i = 0; i < d.values.size(); ++i) {
    const double z = std::isfinite(d.values[i]) ? d.values[i] : kDepthRange;
    const int code = int(std::clamp(std::lround(z / kDepthRange * kCodes), 0L, long(kCodes)));
    out.pixels[3 * i] = std::uint8_t(std::min(code, 255));
    out.pixels[3 * i + 1] = std::uint8_t(std::clamp(code - 255, 0, 255));
    out.pixels[3 * i + 2] = std::uint8_t(std::clamp(code - 510, 0, 255));
  }
  return out;
}

mm::DepthImage decode_depth(const mm::RgbImage& c) {
  mm::DepthImage out(c.width, c.height);
  for (std::size_t i = 0; i < out.values.size(); ++i)
    out.values[i] =
        float((int(c.pixels[3 * i]) + c.pixels[3 * i + 1] + c.pixels[3 * i + 2]) * kDepthRange / kCodes);
  return out;
}

// The receivers: the eye's view as world points, with the slope of their
// surface to the light's axis (for the shadow test's bias) and whether every
// light position sees them (only those are compared).
struct Receivers {
  int width = 0, height = 0;
  std::vector<glm::dvec3> world;
  std::vector<double> slope;  // tan of the angle between the normal and the vertical, clamped
  std::vector<std::uint8_t> inside;
  mm::RgbImage color;
};

Receivers make_receivers(const Options& o, const mm::scene::RenderedFrame& eye_frame, const mm::Camera& eye,
                         const std::array<mm::Camera, 4>& corners) {
  Receivers r;
  r.width = eye_frame.depth.width;
  r.height = eye_frame.depth.height;
  r.color = eye_frame.color;
  const std::size_t n = std::size_t(r.width) * std::size_t(r.height);
  r.world.resize(n);
  r.slope.assign(n, 0);
  r.inside.assign(n, 0);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x)
      r.world[std::size_t(y) * r.width + x] = mm::unproject(eye, x + 0.5, y + 0.5, eye_frame.depth.at(x, y));
  std::array<glm::dmat4, 4> to_light;
  for (int c = 0; c < 4; ++c) to_light[c] = glm::inverse(corners[c].cam_to_world);
  for (int y = 1; y + 1 < r.height; ++y)
    for (int x = 1; x + 1 < r.width; ++x) {
      const std::size_t i = std::size_t(y) * r.width + x;
      // The normal from the neighbours on the side closer to the eye (a
      // silhouette's far side would tilt it).
      auto nearer = [&](std::size_t a, std::size_t b) {
        return eye_frame.depth.values[a] < eye_frame.depth.values[b] ? a : b;
      };
      const std::size_t hx = nearer(i - 1, i + 1), hy = nearer(i - r.width, i + r.width);
      const glm::dvec3 normal = glm::cross(r.world[hx] - r.world[i], r.world[hy] - r.world[i]);
      const double len = glm::length(normal);
      const double ny = len > 0 ? std::abs(normal.y) / len : 1.0;
      r.slope[i] = std::min(8.0, std::sqrt(std::max(0.0, 1 - ny * ny)) / std::max(ny, 1e-6));
      bool in = true;
      for (int c = 0; c < 4 && in; ++c) {
        const mm::Projection p = mm::project(corners[c].k, to_light[c], r.world[i]);
        in = p.z > 0 && p.u >= 1 && p.v >= 1 && p.u <= o.map_size - 1 && p.v <= o.map_size - 1;
      }
      r.inside[i] = in;
    }
  return r;
}

// Adds the point light's shadow image (1 where lit) into `sum`.
void add_shadow_image(const Receivers& r, const mm::Camera& light, const mm::DepthImage& map,
                      std::vector<float>& sum) {
  const glm::dmat4 to_light = glm::inverse(light.cam_to_world);
  for (std::size_t i = 0; i < r.world.size(); ++i) {
    const mm::Projection p = mm::project(light.k, to_light, r.world[i]);
    float lit = 1;
    if (p.z > 0 && p.u >= 0 && p.v >= 0 && p.u < map.width && p.v < map.height) {
      const float occluder = map.at(int(p.u), int(p.v));
      // Constant bias plus the depth change across 1.5 texels of a slanted surface.
      const double bias = 0.01 + 1.5 * (p.z / light.k.fx) * r.slope[i];
      lit = p.z <= occluder + bias ? 1.0f : 0.0f;
    }
    sum[i] += lit;
  }
}

struct Compared {
  double mae = 0, psnr = 0, max_abs = 0;
  std::size_t pixels = 0;
};

Compared compare(const Receivers& r, const std::vector<float>& a, const std::vector<float>& b) {
  Compared c;
  double se = 0, ae = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!r.inside[i]) continue;
    const double d = std::abs(double(a[i]) - b[i]);
    ae += d;
    se += d * d;
    c.max_abs = std::max(c.max_abs, d);
    ++c.pixels;
  }
  c.mae = c.pixels ? ae / double(c.pixels) : 0;
  const double mse = c.pixels ? se / double(c.pixels) : 0;
  c.psnr = mse > 0 ? 10 * std::log10(1 / mse) : 99.0;
  return c;
}

// A deterministic hash in [0, 1) (the same points with any standard library).
double jitter(std::uint32_t i, std::uint32_t salt) {
  std::uint32_t h = i * 0x9E3779B1u ^ (salt * 0x85EBCA77u + 0x27d4eb2fu);
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return (h >> 8) * (1.0 / 16777216.0);
}

// K points stratified over the unit square: a near-square grid of cells,
// one jittered point per cell.
std::vector<glm::dvec2> light_points(int k) {
  const int cols = std::max(1, int(std::lround(std::sqrt(double(k))))), rows = (k + cols - 1) / cols;
  std::vector<glm::dvec2> pts;
  for (int i = 0; i < k; ++i) {
    const int c = i % cols, r = i / cols;
    pts.push_back({(c + jitter(std::uint32_t(i), 1)) / cols, (r + jitter(std::uint32_t(i), 2)) / rows});
  }
  return pts;
}

void write_shadow_png(const Options& o, const Receivers& r, const std::vector<float>& lit, const char* name) {
  mm::RgbImage img = r.color;
  for (std::size_t i = 0; i < lit.size(); ++i)
    for (int ch = 0; ch < 3; ++ch)
      img.pixels[3 * i + ch] = std::uint8_t(std::lround(img.pixels[3 * i + ch] * (0.3 + 0.7 * lit[i])));
  mm::io::write_png(std::filesystem::path(o.out_dir) / name, img);
  // The shadow factor alone (white: lit by the whole light), blue where
  // some light position does not see the receiver (not compared).
  mm::RgbImage factor(r.width, r.height);
  for (std::size_t i = 0; i < lit.size(); ++i) {
    const auto g = std::uint8_t(std::lround(255 * lit[i]));
    factor.pixels[3 * i] = r.inside[i] ? g : 40;
    factor.pixels[3 * i + 1] = r.inside[i] ? g : 40;
    factor.pixels[3 * i + 2] = r.inside[i] ? g : 120;
  }
  mm::io::write_png(std::filesystem::path(o.out_dir) / (std::string("factor_") + name), factor);
}

// The command line into `o`; an exit code when the program should stop
// (--help, or a bad option).
std::optional<int> parse_options(int argc, char** argv, Options& o) {
  CLI::App app{
      "mm_soft_shadows: soft shadows of a rectangular area light from shadow maps interpolated "
      "between its corners (paper 4.3, Figure 13), against rendered shadow maps",
      "mm_soft_shadows"};
  app.add_option("--map-size", o.map_size, "Shadow map side (px)")
      ->capture_default_str()
      ->check(CLI::Range(16, 2048));
  std::string eye_size = "320x240";
  app.add_option("--size", eye_size, "The eye's image size WxH")->capture_default_str();
  app.add_option("--lights", o.lights, "Point lights K on the rectangle (stratified)")
      ->capture_default_str()
      ->check(CLI::Range(4, 4096));
  app.add_option("--light-size", o.light_w, "The rectangle's width along x (m); its depth is 5/8 of it")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 3.0));
  app.add_option("--threshold", o.threshold_px, "Quadtree threshold of the morph maps (px)")
      ->capture_default_str();
  app.add_option("--threads", o.threads, "Threads for rendering and for synthesis (the same for both)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("-o,--output", o.out_dir,
                 "Write the shaded soft shadows (interpolated, rendered, corners) here");
  app.add_option("--maps", o.maps,
                 "interpolated, or nearest: each point light uses the nearest corner's map (a baseline the "
                 "test's bounds must reject)")
      ->capture_default_str()
      ->check(CLI::IsMember({"interpolated", "nearest"}));
  app.add_option("--max-mae", o.max_mae,
                 "Fail unless the interpolated soft shadow's mean abs error is below this");
  app.add_option(
      "--min-gain", o.min_gain_vs_corners,
      "Fail unless the corners-only shadow's error is at least this many times the interpolated's");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (std::sscanf(eye_size.c_str(), "%dx%d", &o.eye_width, &o.eye_height) != 2 || o.eye_width < 8 ||
      o.eye_height < 8) {
    std::fprintf(stderr, "mm_soft_shadows: --size %s is not WxH\n", eye_size.c_str());
    return 2;
  }
  o.light_d = o.light_w * 5.0 / 8.0;
  return std::nullopt;
}

mm::scene::RenderSettings render_settings(int width, int height, int threads) {
  mm::scene::RenderSettings rs;
  rs.width = width;
  rs.height = height;
  rs.threads = threads;
  return rs;
}

// The shadow maps rendered at the light's four corners, (u, v) = (0, 0),
// (1, 0), (0, 1), (1, 1), and their depth codes.
struct CornerMaps {
  std::array<mm::Camera, 4> cameras;
  std::array<mm::DepthImage, 4> depth;
  std::array<mm::RgbImage, 4> code;
  double seconds = 0;
};

CornerMaps render_corner_maps(const Options& o, const mm::scene::RenderSettings& map_rs) {
  const auto t0 = Clock::now();
  const std::array<glm::dvec2, 4> corner_uv = {{{0, 0}, {1, 0}, {0, 1}, {1, 1}}};
  CornerMaps m;
  for (int c = 0; c < 4; ++c) {
    m.cameras[c] = light_camera(o, corner_uv[c].x, corner_uv[c].y);
    m.depth[c] = mm::scene::render_museum(m.cameras[c], map_rs).depth;
    m.code[c] = encode_depth(m.depth[c]);
  }
  m.seconds = seconds_since(t0);
  return m;
}

// Two triangles of the 2 x 2 lattice, as the lattice encoder makes them:
// lower (0,0) (1,0) (0,1) and upper (1,1) (0,1) (1,0).
constexpr std::array<std::array<int, 3>, 2> kTriangles = {{{0, 1, 2}, {3, 2, 1}}};

// The morph maps between the corners: one three-source projective face per
// triangle.
struct MorphMaps {
  std::array<mm::bs::Face, 2> faces;
  std::size_t blocks = 0;
  std::size_t bytes = 0;  // the two face chunks in a stream
  double seconds = 0;
};

std::size_t face_bytes(const std::array<mm::bs::Face, 2>& faces, int map_size) {
  mm::bs::SequenceHeader h;
  h.width = h.height = std::uint32_t(map_size);
  h.node_count = 4;
  h.face_count = 2;
  mm::bs::StreamWriter w(h);
  const std::size_t before = w.size();
  for (const auto& f : faces) w.face(f);
  return w.size() - before;
}

MorphMaps encode_morph_maps(const Options& o, const CornerMaps& corners) {
  const auto t0 = Clock::now();
  mm::enc::ArcSettings arc;
  arc.motion_model = 1;
  arc.threshold_px = o.threshold_px;
  MorphMaps m;
  for (int f = 0; f < 2; ++f) {
    const std::array<int, 3>& tri = kTriangles[f];
    std::vector<mm::enc::SourceView> sources;
    for (int s = 0; s < 3; ++s)
      sources.push_back({&corners.code[tri[s]], &corners.depth[tri[s]], corners.cameras[tri[s]]});
    m.faces[f] = mm::enc::encode_projective_face(sources, {}, arc).face;
    m.faces[f].face_id = std::uint32_t(f);
    m.faces[f].node_ids = {std::uint32_t(tri[0]), std::uint32_t(tri[1]), std::uint32_t(tri[2])};
    m.faces[f].resampling = 0;
    m.blocks += m.faces[f].blocks.size();
  }
  m.seconds = seconds_since(t0);
  m.bytes = face_bytes(m.faces, o.map_size);
  return m;
}

// The shadow map of the light at (u, v) on the rectangle, synthesised by the
// decoder from the corners' (or, with --maps nearest, the nearest corner's).
mm::DepthImage interpolated_map(const Options& o, const CornerMaps& corners, const MorphMaps& maps,
                                const glm::dvec2& uv, const mm::core::SynthesisOptions& so,
                                mm::core::SynthesisScratch& scratch) {
  // Lower triangle when u + v <= 1: weights (1 - u - v, u, v) of (0,0),
  // (1,0), (0,1); else (u + v - 1, 1 - u, 1 - v) of (1,1), (0,1), (1,0).
  const bool lower = uv.x + uv.y <= 1;
  const int f = lower ? 0 : 1;
  auto w = [](double x) { return std::uint32_t(std::lround(std::clamp(x, 0.0, 1.0) * 65536)); };
  const std::uint32_t t = lower ? w(uv.x) : w(1 - uv.x);
  const std::uint32_t t2 = std::min(lower ? w(uv.y) : w(1 - uv.y), 65536 - t);
  const std::array<int, 3>& tri = kTriangles[f];
  const mm::RgbImage* srcs[3] = {&corners.code[tri[0]], &corners.code[tri[1]], &corners.code[tri[2]]};
  mm::RgbImage code;
  mm::core::synthesize(maps.faces[f], std::span<const mm::RgbImage* const>(srcs, 3),
                       mm::core::face_params(maps.faces[f], t, nullptr, t2), so, scratch, code);
  const int nearest_corner = (uv.x < 0.5 ? 0 : 1) + (uv.y < 0.5 ? 0 : 2);
  return o.maps == "nearest" ? corners.depth[nearest_corner] : decode_depth(code);
}

// The soft shadows (the mean of the point lights' shadow images) from
// interpolated maps, from rendered maps and from the four corners alone,
// with what producing them took.
struct SoftShadows {
  std::vector<float> interpolated, rendered, corners;
  double s_interp = 0, s_render = 0, s_test = 0;
  double depth_err = 0;  // summed over texels, m
  std::size_t depth_bad = 0, depth_px = 0;
};

// Where the interpolated map's depth differs from the rendered one's.
void compare_maps(const mm::DepthImage& interp, const mm::DepthImage& rendered, SoftShadows& s) {
  for (std::size_t i = 0; i < interp.values.size(); ++i) {
    const double d = std::abs(double(interp.values[i]) - rendered.values[i]);
    s.depth_err += d;
    s.depth_bad += d > 0.02;
    ++s.depth_px;
  }
}

SoftShadows soft_shadows(const Options& o, const CornerMaps& corners, const MorphMaps& maps,
                         const Receivers& rec, const std::vector<glm::dvec2>& pts,
                         const mm::scene::RenderSettings& map_rs) {
  const std::size_t n = rec.world.size();
  SoftShadows s;
  s.interpolated.assign(n, 0);
  s.rendered.assign(n, 0);
  s.corners.assign(n, 0);
  mm::core::SynthesisOptions so;
  so.resampling = mm::core::Resampling::nearest;
  so.threads = o.threads;
  mm::core::SynthesisScratch scratch;
  for (const glm::dvec2& uv : pts) {
    const mm::Camera light = light_camera(o, uv.x, uv.y);
    auto ti = Clock::now();
    const mm::DepthImage interp = interpolated_map(o, corners, maps, uv, so, scratch);
    s.s_interp += seconds_since(ti);
    ti = Clock::now();
    const mm::DepthImage rendered = mm::scene::render_museum(light, map_rs).depth;
    s.s_render += seconds_since(ti);
    compare_maps(interp, rendered, s);
    ti = Clock::now();
    add_shadow_image(rec, light, interp, s.interpolated);
    s.s_test += seconds_since(ti);
    add_shadow_image(rec, light, rendered, s.rendered);
  }
  for (int c = 0; c < 4; ++c) add_shadow_image(rec, corners.cameras[c], corners.depth[c], s.corners);
  for (std::size_t i = 0; i < n; ++i) {
    s.interpolated[i] /= float(pts.size());
    s.rendered[i] /= float(pts.size());
    s.corners[i] /= 4.0f;
  }
  return s;
}

// The figures compared: interpolated and corners-only against rendered.
struct Results {
  Compared interp, corners;
  double penumbra = 0;  // compared receivers neither fully lit nor fully shadowed
};

Results compare_shadows(const Receivers& rec, const SoftShadows& s) {
  Results r;
  r.interp = compare(rec, s.interpolated, s.rendered);
  r.corners = compare(rec, s.corners, s.rendered);
  for (std::size_t i = 0; i < s.rendered.size(); ++i)
    r.penumbra += rec.inside[i] && s.rendered[i] > 0.02 && s.rendered[i] < 0.98;
  return r;
}

void print_report(const Options& o, std::size_t lights, const CornerMaps& corners, const MorphMaps& maps,
                  const SoftShadows& s, const Results& r) {
  const Compared &ci = r.interp, &cc = r.corners;
  const double k = double(lights);
  std::printf(
      "mm_soft_shadows: %dx%d shadow maps, eye %dx%d, %zu point lights on a %.2f x %.2f m rectangle (%s "
      "maps)\n",
      o.map_size, o.map_size, o.eye_width, o.eye_height, lights, o.light_w, o.light_d, o.maps.c_str());
  std::printf(
      "  morph maps: 2 three-source faces, %zu blocks, %zu bytes; 4 corner maps rendered in %.2f s, "
      "faces encoded in %.2f s\n",
      maps.blocks, maps.bytes, corners.seconds, maps.seconds);
  std::printf(
      "  shadow maps: interpolated %.2f ms each, rendered %.2f ms each (%.1fx); interpolated vs rendered "
      "depth: mean %.2f cm, %.2f%% of texels off by > 2 cm\n",
      1e3 * s.s_interp / k, 1e3 * s.s_render / k, s.s_render / s.s_interp,
      100 * s.depth_err / double(s.depth_px), 100.0 * double(s.depth_bad) / double(s.depth_px));
  std::printf("  shadow test: %.2f ms per light; %zu receiver pixels compared, %.1f%% in the penumbra\n",
              1e3 * s.s_test / k, ci.pixels, 100 * r.penumbra / double(std::max<std::size_t>(1, ci.pixels)));
  std::printf(
      "  soft shadow vs %zu rendered maps: interpolated maps MAE %.4f, PSNR %.2f dB, max %.2f; "
      "4 corner lights MAE %.4f, PSNR %.2f dB (%.1fx the error)\n",
      lights, ci.mae, ci.psnr, ci.max_abs, cc.mae, cc.psnr, ci.mae > 0 ? cc.mae / ci.mae : 0.0);
  std::printf(
      "  total: interpolated %.2f s (4 renders + encode + %zu syntheses), rendered %.2f s (%zu renders)\n",
      corners.seconds + maps.seconds + s.s_interp, lights, s.s_render, lights);
}

void write_figures(const Options& o, const Receivers& rec, const SoftShadows& s) {
  std::filesystem::create_directories(o.out_dir);
  write_shadow_png(o, rec, s.interpolated, "soft_interpolated.png");
  write_shadow_png(o, rec, s.rendered, "soft_rendered.png");
  write_shadow_png(o, rec, s.corners, "soft_corners.png");
}

// The test's bounds (those given); 1 if one is missed, else 0.
int check_bounds(const Options& o, const Results& r, std::size_t receivers) {
  const Compared &ci = r.interp, &cc = r.corners;
  int status = 0;
  if (o.max_mae >= 0 && !(ci.mae <= o.max_mae)) {
    std::fprintf(stderr, "FAIL: interpolated soft shadow MAE %.4f > %.4f\n", ci.mae, o.max_mae);
    status = 1;
  }
  if (o.min_gain_vs_corners >= 0 && !(cc.mae >= o.min_gain_vs_corners * ci.mae)) {
    std::fprintf(stderr, "FAIL: the 4 corners' MAE %.4f is not %.1fx the interpolated %.4f\n", cc.mae,
                 o.min_gain_vs_corners, ci.mae);
    status = 1;
  }
  if (ci.pixels < receivers / 10 || r.penumbra < 0.01 * double(ci.pixels)) {
    std::fprintf(stderr, "FAIL: too few receivers (%zu) or penumbra pixels (%.0f) to measure\n", ci.pixels,
                 r.penumbra);
    status = 1;
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const std::optional<int> exit_code = parse_options(argc, argv, o)) return *exit_code;
  const mm::scene::RenderSettings map_rs = render_settings(o.map_size, o.map_size, o.threads);
  const mm::scene::RenderSettings eye_rs = render_settings(o.eye_width, o.eye_height, o.threads);

  // 1. The four corner shadow maps, rendered; the morph maps between them.
  const CornerMaps corners = render_corner_maps(o, map_rs);
  const MorphMaps maps = encode_morph_maps(o, corners);
  // 2. The receivers.
  const mm::Camera eye = eye_camera(o);
  const Receivers rec = make_receivers(o, mm::scene::render_museum(eye, eye_rs), eye, corners.cameras);
  // 3. K point lights: shadow maps interpolated by the decoder, and rendered.
  const std::vector<glm::dvec2> pts = light_points(o.lights);
  const SoftShadows shadows = soft_shadows(o, corners, maps, rec, pts, map_rs);
  // 4. The soft shadows compared, reported and checked.
  const Results results = compare_shadows(rec, shadows);
  print_report(o, pts.size(), corners, maps, shadows, results);
  if (!o.out_dir.empty()) write_figures(o, rec, shadows);
  return check_bounds(o, results, rec.world.size());
}
