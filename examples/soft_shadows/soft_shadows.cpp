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

}  // namespace

int main(int argc, char** argv) {
  Options o;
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
  CLI11_PARSE(app, argc, argv);
  if (std::sscanf(eye_size.c_str(), "%dx%d", &o.eye_width, &o.eye_height) != 2 || o.eye_width < 8 ||
      o.eye_height < 8) {
    std::fprintf(stderr, "mm_soft_shadows: --size %s is not WxH\n", eye_size.c_str());
    return 2;
  }
  o.light_d = o.light_w * 5.0 / 8.0;

  mm::scene::RenderSettings map_rs;
  map_rs.width = map_rs.height = o.map_size;
  map_rs.threads = o.threads;
  mm::scene::RenderSettings eye_rs;
  eye_rs.width = o.eye_width;
  eye_rs.height = o.eye_height;
  eye_rs.threads = o.threads;

  // 1. The four corner shadow maps, rendered; the morph maps between them.
  auto t0 = Clock::now();
  const std::array<glm::dvec2, 4> corner_uv = {{{0, 0}, {1, 0}, {0, 1}, {1, 1}}};
  std::array<mm::Camera, 4> corners;
  std::array<mm::DepthImage, 4> corner_depth;
  std::array<mm::RgbImage, 4> corner_code;
  for (int c = 0; c < 4; ++c) {
    corners[c] = light_camera(o, corner_uv[c].x, corner_uv[c].y);
    corner_depth[c] = mm::scene::render_museum(corners[c], map_rs).depth;
    corner_code[c] = encode_depth(corner_depth[c]);
  }
  const double s_corners = seconds_since(t0);
  t0 = Clock::now();
  // Two triangles of the 2 x 2 lattice, as the lattice encoder makes them:
  // lower (0,0) (1,0) (0,1) and upper (1,1) (0,1) (1,0).
  const std::array<std::array<int, 3>, 2> tri = {{{0, 1, 2}, {3, 2, 1}}};
  mm::enc::ArcSettings arc;
  arc.motion_model = 1;
  arc.threshold_px = o.threshold_px;
  std::array<mm::bs::Face, 2> faces;
  std::size_t blocks = 0;
  for (int f = 0; f < 2; ++f) {
    std::vector<mm::enc::SourceView> sources;
    for (int s = 0; s < 3; ++s)
      sources.push_back({&corner_code[tri[f][s]], &corner_depth[tri[f][s]], corners[tri[f][s]]});
    faces[f] = mm::enc::encode_projective_face(sources, {}, arc).face;
    faces[f].face_id = std::uint32_t(f);
    faces[f].node_ids = {std::uint32_t(tri[f][0]), std::uint32_t(tri[f][1]), std::uint32_t(tri[f][2])};
    faces[f].resampling = 0;
    blocks += faces[f].blocks.size();
  }
  const double s_encode = seconds_since(t0);
  std::size_t map_bytes = 0;
  {
    mm::bs::SequenceHeader h;
    h.width = h.height = std::uint32_t(o.map_size);
    h.node_count = 4;
    h.face_count = 2;
    mm::bs::StreamWriter w(h);
    const std::size_t before = w.size();
    for (const auto& f : faces) w.face(f);
    map_bytes = w.size() - before;
  }

  // 2. The receivers.
  const mm::Camera eye = eye_camera(o);
  const mm::scene::RenderedFrame eye_frame = mm::scene::render_museum(eye, eye_rs);
  const Receivers rec = make_receivers(o, eye_frame, eye, corners);

  // 3. K point lights: shadow maps interpolated by the decoder, and rendered.
  const std::vector<glm::dvec2> pts = light_points(o.lights);
  const std::size_t n = rec.world.size();
  std::vector<float> lit_interp(n, 0), lit_render(n, 0), lit_corners(n, 0);
  mm::core::SynthesisOptions so;
  so.resampling = mm::core::Resampling::nearest;
  so.threads = o.threads;
  mm::core::SynthesisScratch scratch;
  double s_interp = 0, s_render = 0, s_test = 0, depth_err = 0;
  std::size_t depth_bad = 0, depth_px = 0;
  for (const glm::dvec2& uv : pts) {
    const mm::Camera light = light_camera(o, uv.x, uv.y);
    // Lower triangle when u + v <= 1: weights (1 - u - v, u, v) of (0,0),
    // (1,0), (0,1); else (u + v - 1, 1 - u, 1 - v) of (1,1), (0,1), (1,0).
    const bool lower = uv.x + uv.y <= 1;
    const int f = lower ? 0 : 1;
    auto w = [](double x) { return std::uint32_t(std::lround(std::clamp(x, 0.0, 1.0) * 65536)); };
    const std::uint32_t t = lower ? w(uv.x) : w(1 - uv.x);
    const std::uint32_t t2 = std::min(lower ? w(uv.y) : w(1 - uv.y), 65536 - t);
    const mm::RgbImage* srcs[3] = {&corner_code[tri[f][0]], &corner_code[tri[f][1]], &corner_code[tri[f][2]]};
    auto ti = Clock::now();
    mm::RgbImage code;
    mm::core::synthesize(faces[f], std::span<const mm::RgbImage* const>(srcs, 3),
                         mm::core::face_params(faces[f], t, nullptr, t2), so, scratch, code);
    const int nearest_corner = (uv.x < 0.5 ? 0 : 1) + (uv.y < 0.5 ? 0 : 2);
    const mm::DepthImage interp = o.maps == "nearest" ? corner_depth[nearest_corner] : decode_depth(code);
    s_interp += seconds_since(ti);
    ti = Clock::now();
    const mm::DepthImage rendered = mm::scene::render_museum(light, map_rs).depth;
    s_render += seconds_since(ti);
    for (std::size_t i = 0; i < interp.values.size(); ++i) {
      const double d = std::abs(double(interp.values[i]) - rendered.values[i]);
      depth_err += d;
      depth_bad += d > 0.02;
      ++depth_px;
    }
    ti = Clock::now();
    add_shadow_image(rec, light, interp, lit_interp);
    s_test += seconds_since(ti);
    add_shadow_image(rec, light, rendered, lit_render);
  }
  for (int c = 0; c < 4; ++c) add_shadow_image(rec, corners[c], corner_depth[c], lit_corners);
  for (std::size_t i = 0; i < n; ++i) {
    lit_interp[i] /= float(pts.size());
    lit_render[i] /= float(pts.size());
    lit_corners[i] /= 4.0f;
  }
  const Compared ci = compare(rec, lit_interp, lit_render), cc = compare(rec, lit_corners, lit_render);
  double penumbra = 0;
  for (std::size_t i = 0; i < n; ++i)
    penumbra += rec.inside[i] && lit_render[i] > 0.02 && lit_render[i] < 0.98;

  std::printf(
      "mm_soft_shadows: %dx%d shadow maps, eye %dx%d, %zu point lights on a %.2f x %.2f m rectangle (%s "
      "maps)\n",
      o.map_size, o.map_size, o.eye_width, o.eye_height, pts.size(), o.light_w, o.light_d, o.maps.c_str());
  std::printf(
      "  morph maps: 2 three-source faces, %zu blocks, %zu bytes; 4 corner maps rendered in %.2f s, "
      "faces encoded in %.2f s\n",
      blocks, map_bytes, s_corners, s_encode);
  std::printf(
      "  shadow maps: interpolated %.2f ms each, rendered %.2f ms each (%.1fx); interpolated vs rendered "
      "depth: mean %.2f cm, %.2f%% of texels off by > 2 cm\n",
      1e3 * s_interp / double(pts.size()), 1e3 * s_render / double(pts.size()), s_render / s_interp,
      100 * depth_err / double(depth_px), 100.0 * double(depth_bad) / double(depth_px));
  std::printf("  shadow test: %.2f ms per light; %zu receiver pixels compared, %.1f%% in the penumbra\n",
              1e3 * s_test / double(pts.size()), ci.pixels,
              100 * penumbra / double(std::max<std::size_t>(1, ci.pixels)));
  std::printf(
      "  soft shadow vs %zu rendered maps: interpolated maps MAE %.4f, PSNR %.2f dB, max %.2f; "
      "4 corner lights MAE %.4f, PSNR %.2f dB (%.1fx the error)\n",
      pts.size(), ci.mae, ci.psnr, ci.max_abs, cc.mae, cc.psnr, ci.mae > 0 ? cc.mae / ci.mae : 0.0);
  std::printf(
      "  total: interpolated %.2f s (4 renders + encode + %zu syntheses), rendered %.2f s (%zu renders)\n",
      s_corners + s_encode + s_interp, pts.size(), s_render, pts.size());

  if (!o.out_dir.empty()) {
    std::filesystem::create_directories(o.out_dir);
    write_shadow_png(o, rec, lit_interp, "soft_interpolated.png");
    write_shadow_png(o, rec, lit_render, "soft_rendered.png");
    write_shadow_png(o, rec, lit_corners, "soft_corners.png");
  }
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
  if (ci.pixels < n / 10 || penumbra < 0.01 * double(ci.pixels)) {
    std::fprintf(stderr, "FAIL: too few receivers (%zu) or penumbra pixels (%.0f) to measure\n", ci.pixels,
                 penumbra);
    status = 1;
  }
  return status;
}
