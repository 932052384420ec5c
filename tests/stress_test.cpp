// Numerical stress (ctest -L stress): depths at the edges of float, NaN and
// negative depths, points behind the camera, extreme fields of view, offsets
// across the whole frame, a turn of nearly 90 degrees, all-sky views, t out
// of range, a 10,001-frame sequence, 1x1, 1x64 and 64x1 frames, a keyframe
// every frame and an 8192x8192 frame. Each test asserts a bound, not only
// that nothing crashed.
#include <gtest/gtest.h>
#include <malloc.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <new>
#include <numbers>
#include <tuple>

#include "mm/analysis/metrics.h"
#include "mm/analysis/reference.h"
#include "mm/bitstream/stream.h"
#include "mm/core/synthesize.h"
#include "mm/encoder/arc_encoder.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/encoder/sequence_encoder.h"
#include "mmdec/mmdec.h"
#include "museum_arc.h"

// Heap accounting for the memory test: every operator new in this binary is
// counted (the decoder's buffers are all std::vector; dav1d and zstd use
// malloc for small contexts only).
std::atomic<std::size_t> g_heap_bytes{0}, g_heap_peak{0};

void* counted_alloc(std::size_t n) {
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  const std::size_t now = g_heap_bytes += malloc_usable_size(p);
  std::size_t peak = g_heap_peak.load();
  while (now > peak && !g_heap_peak.compare_exchange_weak(peak, now)) {
  }
  return p;
}

void counted_free(void* p) {
  if (!p) return;
  g_heap_bytes -= malloc_usable_size(p);
  std::free(p);
}

void* operator new(std::size_t n) {
  return counted_alloc(n);
}
void* operator new[](std::size_t n) {
  return counted_alloc(n);
}
void operator delete(void* p) noexcept {
  counted_free(p);
}
void operator delete[](void* p) noexcept {
  counted_free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  counted_free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  counted_free(p);
}

namespace {

using mm::testing::MuseumArc;

struct Quality {
  double codec = 0, exact = 0, repeat = 0;
};

Quality quality(const MuseumArc& arc, const mm::enc::ArcEncoding& enc,
                const std::vector<std::uint8_t>* mask = nullptr) {
  mm::analysis::PsnrAccumulator codec, exact, repeat;
  const mm::RgbImage* sources[2] = {&arc.frames.front().color, &arc.frames.back().color};
  const int spacing = int(arc.frames.size()) - 1;
  mm::core::SynthesisScratch scratch;
  mm::core::SynthesisOptions options;
  options.resampling = mm::core::Resampling::bilinear;
  for (int k = 1; k < spacing; ++k) {
    const mm::RgbImage& truth = arc.frames[std::size_t(k)].color;
    const std::uint32_t t = enc.t[std::size_t(k - 1)];
    const auto* exact_params = enc.face.motion_model == 1 ? &enc.projective[std::size_t(k - 1)] : nullptr;
    mm::RgbImage out;
    mm::core::synthesize(enc.face, sources, mm::core::face_params(enc.face, t, exact_params), options,
                         scratch, out);
    codec.add(mm::analysis::psnr(out, truth, mask));
    exact.add(mm::analysis::psnr(
        mm::analysis::exact_reprojection(arc.a(), arc.b(), arc.cameras[std::size_t(k)], t).image, truth, mask));
    repeat.add(mm::analysis::psnr(2 * k <= spacing ? *sources[0] : *sources[1], truth, mask));
  }
  return {codec.total().rgb, exact.total().rgb, repeat.total().rgb};
}

mm::enc::ArcSettings automatic() {
  mm::enc::ArcSettings s;
  s.motion_model = -1;
  return s;
}

// An arc between two cameras of our own, with `frames` evenly placed between.
MuseumArc custom_arc(const mm::Camera& a, const mm::Camera& b, int frames, int width, int height) {
  MuseumArc arc;
  for (int i = 0; i <= frames; ++i) {
    const double s = double(i) / frames;
    mm::Camera c = a;
    c.cam_to_world[3] = a.cam_to_world[3] + (b.cam_to_world[3] - a.cam_to_world[3]) * s;
    arc.cameras.push_back(c);
    arc.frames.push_back(mm::scene::render_museum(c, {width, height, 1, 0}));
  }
  return arc;
}

mm::Camera camera_at(glm::dvec3 eye, double hfov_degrees, int width, int height) {
  mm::Camera c;
  c.k.fx = c.k.fy = 0.5 * width / std::tan(hfov_degrees * std::numbers::pi / 360.0);
  c.k.cx = 0.5 * width;
  c.k.cy = 0.5 * height;
  c.cam_to_world[3] = glm::dvec4(eye, 1.0);
  return c;
}

// A camera at `eye` looking at `target` (world +Y up unless the view is
// vertical, then world -Z up).
mm::Camera camera_looking(glm::dvec3 eye, glm::dvec3 target, double hfov_degrees, int width, int height) {
  mm::Camera c = camera_at(eye, hfov_degrees, width, height);
  const glm::dvec3 back = glm::normalize(eye - target);
  const glm::dvec3 up_hint = std::abs(back.y) > 0.99 ? glm::dvec3(0, 0, -1) : glm::dvec3(0, 1, 0);
  const glm::dvec3 right = glm::normalize(glm::cross(up_hint, back));
  c.cam_to_world[0] = glm::dvec4(right, 0);
  c.cam_to_world[1] = glm::dvec4(glm::cross(back, right), 0);
  c.cam_to_world[2] = glm::dvec4(back, 0);
  return c;
}

// An arc of our own cameras, rendered (`sky`: the ceiling open).
MuseumArc arc_of(const std::vector<mm::Camera>& cameras, int width, int height, bool sky = false) {
  MuseumArc arc;
  for (const mm::Camera& c : cameras) {
    arc.cameras.push_back(c);
    arc.frames.push_back(mm::scene::render_museum(c, {width, height, 1, 0, sky}));
  }
  return arc;
}

// A walk whose first keyframe has 4 x 4 patches of the given depths: the
// quality of the in-betweens away from the patches (40 px around each),
// damaged and clean, and the motion model the encoder chose.
struct Damaged {
  Quality q, q_clean;
  int motion_model = 0;
};
Damaged with_depth_patches(const std::vector<std::tuple<int, int, float>>& patches) {
  const MuseumArc clean = mm::testing::render_museum_arc(mm::scene::PathKind::walk, 60, 8, 8, 320, 180);
  MuseumArc damaged = clean;
  mm::DepthImage& d = damaged.frames[0].depth;
  std::vector<std::uint8_t> mask(std::size_t(320 * 180), 1);
  for (const auto& [x0, y0, value] : patches) {
    for (int y = y0; y < y0 + 4; ++y)
      for (int x = x0; x < x0 + 4; ++x) d.at(x, y) = value;
    for (int y = std::max(0, y0 - 40); y < std::min(180, y0 + 44); ++y)
      for (int x = std::max(0, x0 - 40); x < std::min(320, x0 + 44); ++x) mask[std::size_t(y * 320 + x)] = 0;
  }
  const auto enc = mm::enc::encode_arc(damaged.a(), damaged.b(), damaged.inbetween(), automatic());
  return {quality(damaged, enc, &mask),
          quality(clean, mm::enc::encode_arc(clean.a(), clean.b(), clean.inbetween(), automatic()), &mask),
          enc.face.motion_model};
}

TEST(Stress, DepthAtTheEdgesOfFloatStaysLocal) {
  // A speck a micrometre from the lens, a patch at 1e9 m, sky marked as inf
  // and as Blender's 1e10: every kind of extreme depth in one keyframe.
  const Damaged r = with_depth_patches({{60, 60, 1e-6f},
                                        {200, 40, 1e9f},
                                        {250, 120, std::numeric_limits<float>::infinity()},
                                        {100, 140, 1e10f}});
  std::printf("extreme depths: away from the patches %.2f dB (clean %.2f dB), motion model %d\n", r.q.codec,
              r.q_clean.codec, r.motion_model);
  EXPECT_GE(r.q.codec, r.q_clean.codec - 0.5)
      << "a few extreme pixels must not degrade the rest of the frame";
}

// The input readers refuse NaN and negative depths (input_reader_test); a
// program calling the encoder library directly may not: such pixels must
// stay as local as the extreme ones above.
TEST(Stress, NanAndNegativeDepthsFedToTheLibraryStayLocal) {
  const float inf = std::numeric_limits<float>::infinity();
  const Damaged r = with_depth_patches({{60, 60, std::numeric_limits<float>::quiet_NaN()},
                                        {200, 40, -1.0f},
                                        {250, 120, -inf},
                                        {100, 140, -1e-6f}});
  std::printf("NaN and negative depths: away from the patches %.2f dB (clean %.2f dB), motion model %d\n",
              r.q.codec, r.q_clean.codec, r.motion_model);
  EXPECT_TRUE(std::isfinite(r.q.codec));
  EXPECT_GE(r.q.codec, r.q_clean.codec - 0.5);
}

TEST(Stress, PointsBehindTheDestinationCamera) {
  // Walk 4.5 m forward: the pedestals and spheres pass behind the camera.
  const mm::Camera a = camera_at({-0.3, 1.3, 1.5}, 60, 320, 180);
  const mm::Camera b = camera_at({-0.3, 1.3, -3.0}, 60, 320, 180);
  const MuseumArc arc = custom_arc(a, b, 6, 320, 180);
  const auto enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), automatic());
  const Quality q = quality(arc, enc);
  std::printf("passing objects: in-betweens %.2f dB, exact reprojection %.2f dB, repeat %.2f dB\n", q.codec,
              q.exact, q.repeat);
  EXPECT_TRUE(std::isfinite(q.codec));
  EXPECT_GE(q.codec, q.exact - 1.5);
  EXPECT_GE(q.codec, q.repeat + 1.0);
}

TEST(Stress, ExtremeFieldsOfView) {
  for (double fov : {1.0, 170.0}) {
    // A sideways move of about 10 px at the back wall.
    const double step = fov < 10 ? 0.002 : 0.3;
    const mm::Camera a = camera_at({0.2, 1.4, 1.5}, fov, 320, 180);
    const mm::Camera b = camera_at({0.2 + step, 1.45, 1.5}, fov, 320, 180);
    const MuseumArc arc = custom_arc(a, b, 4, 320, 180);
    const auto enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), automatic());
    const Quality q = quality(arc, enc);
    std::printf("fov %.0f degrees: in-betweens %.2f dB, exact %.2f dB, repeat %.2f dB, %zu blocks\n", fov,
                q.codec, q.exact, q.repeat, enc.face.blocks.size());
    EXPECT_GE(q.codec, q.exact - 1.0) << fov;
    EXPECT_GE(q.codec, q.repeat + 3.0) << fov;
  }
}

TEST(Stress, ObjectsCrossingTheWholeFrame) {
  // Keys 2.4 m apart sideways: near objects move by more than the frame width.
  const mm::Camera a = camera_at({-1.2, 1.5, 0.0}, 60, 320, 180);
  const mm::Camera b = camera_at({1.2, 1.5, 0.0}, 60, 320, 180);
  const MuseumArc arc = custom_arc(a, b, 8, 320, 180);
  const auto enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), automatic());
  std::int64_t largest = 0;
  for (const auto& blk : enc.face.blocks) largest = std::max<std::int64_t>(largest, std::abs(blk.linear_x));
  const Quality q = quality(arc, enc);
  std::printf("crossing the frame: in-betweens %.2f dB, exact %.2f dB, repeat %.2f dB\n", q.codec, q.exact,
              q.repeat);
  EXPECT_GE(q.codec, q.exact - 1.0);
  EXPECT_GE(q.codec, q.repeat + 3.0);
}

TEST(Stress, ACameraTurningNearly90DegreesKeepsItsOrder) {
  // Around the room's centre piece by 88 degrees between two keyframes: the
  // in-between views look up to 44 degrees away from the common frame the
  // priority is ordered in, near the 90 degrees where a view-independent
  // order stops being right (priority.h). The encoder's Z-buffer check must
  // find the order valid almost everywhere, and the in-betweens must beat
  // repeating a keyframe.
  const glm::dvec3 centre(0.0, 1.2, -3.5);
  std::vector<mm::Camera> cameras;
  constexpr int kSpacing = 8;
  for (int i = 0; i <= kSpacing; ++i) {
    const double a = (-44.0 + 88.0 * i / kSpacing) * std::numbers::pi / 180.0;
    const glm::dvec3 eye = centre + glm::dvec3(2.5 * std::sin(a), 0.4, 2.5 * std::cos(a));
    cameras.push_back(camera_looking(eye, centre, 60, 160, 96));
  }
  const MuseumArc arc = arc_of(cameras, 160, 96);
  const auto enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), automatic());
  const Quality q = quality(arc, enc);
  const double shown = double(kSpacing - 1) * 160 * 96;
  const double violating = double(enc.stats.priority_violations) / shown;
  std::printf(
      "88-degree turn: in-betweens %.2f dB, exact %.2f dB, repeat %.2f dB, %.3f%% of pixels out of "
      "order, motion model %d\n",
      q.codec, q.exact, q.repeat, 100 * violating, enc.stats.motion_model);
  EXPECT_FALSE(enc.stats.still);
  EXPECT_LT(violating, 0.02) << "the drawing order must hold over a turn of less than 90 degrees";
  EXPECT_TRUE(std::isfinite(q.codec));
  EXPECT_GE(q.codec, q.repeat + 1.0);
}

TEST(Stress, AnAllSkyViewMovesOnlyWhenTheCameraTurns) {
  // Looking straight up through the open ceiling: every depth is +inf. A
  // sideways move changes nothing at infinity (a still arc, no blocks); a
  // turn about the view axis moves every pixel, and the blocks must then
  // carry the sky as well as exact reprojection does.
  const float inf = std::numeric_limits<float>::infinity();
  const glm::dvec3 eye(0.0, 1.6, -1.0), up(0.0, 10.0, -1.0);
  const mm::Camera base = camera_looking(eye, up, 20, 96, 96);
  std::vector<mm::Camera> sideways, turning;
  for (int i = 0; i <= 4; ++i) {
    const glm::dvec3 shift(0.1 * i, 0, 0);
    sideways.push_back(camera_looking(eye + shift, up + shift, 20, 96, 96));
    mm::Camera c = base;
    const double a = 3.0 * i * std::numbers::pi / 180.0;  // 12 degrees in all
    c.cam_to_world = base.cam_to_world * glm::dmat4(glm::dvec4(std::cos(a), std::sin(a), 0, 0),
                                                    glm::dvec4(-std::sin(a), std::cos(a), 0, 0),
                                                    glm::dvec4(0, 0, 1, 0), glm::dvec4(0, 0, 0, 1));
    turning.push_back(c);
  }
  const MuseumArc still = arc_of(sideways, 96, 96, true), turn = arc_of(turning, 96, 96, true);
  for (const MuseumArc* arc : {&still, &turn})
    for (const auto& f : arc->frames)
      for (float d : f.depth.values) ASSERT_EQ(d, inf) << "the view must be all sky";
  const auto still_enc = mm::enc::encode_arc(still.a(), still.b(), still.inbetween(), automatic());
  EXPECT_TRUE(still_enc.stats.still) << "sky at infinity does not move when the camera only moves";
  EXPECT_TRUE(still_enc.face.blocks.empty());
  const auto enc = mm::enc::encode_arc(turn.a(), turn.b(), turn.inbetween(), automatic());
  const Quality q = quality(turn, enc);
  std::printf(
      "all sky, turning: in-betweens %.2f dB, exact %.2f dB, repeat %.2f dB, %zu blocks, motion model %d\n",
      q.codec, q.exact, q.repeat, enc.face.blocks.size(), enc.stats.motion_model);
  EXPECT_FALSE(enc.stats.still);
  EXPECT_GE(q.codec, q.exact - 1.0);
  EXPECT_GE(q.codec, q.repeat + 3.0);
}

std::vector<std::uint8_t> tiny_stream_with_t(std::uint32_t t) {
  mm::bs::SequenceHeader h;
  h.width = h.height = 4;
  h.frame_count = 2;
  h.node_count = 2;
  h.face_count = 1;
  mm::bs::StreamWriter w(h);
  mm::RgbImage img(4, 4);
  for (std::uint32_t i = 0; i < 2; ++i) {
    mm::bs::Node n;
    n.node_id = i;
    const auto coded = mm::enc::encode_keyframe(img, {});
    n.keyframe_codec = coded.codec;
    n.payload = coded.payload;
    w.node(n);
  }
  mm::bs::Face f;
  f.max_block_log2 = 2;
  f.node_ids = {0, 1, 0};
  w.face(f);
  w.frame(mm::bs::node_frame(0, 0));
  w.frame(mm::bs::face_frame(1, 0, t));
  return w.finish();
}

TEST(Stress, TOutsideZeroToOneIsRejected) {
  // spec.md: t is in [0, 65536]; extrapolation is refused, not clamped.
  for (std::uint32_t t : {65536u, 65537u, 0xFFFFFFFFu}) {
    const auto bytes = tiny_stream_with_t(t);
    MmdecSettings s;
    mmdec_default_settings(&s);
    MmdecContext* c = nullptr;
    const int r = mmdec_open(&c, bytes.data(), bytes.size(), &s);
    if (t <= 65536) {
      EXPECT_EQ(r, 0) << mmdec_last_error(c);
      MmdecPicture p;
      EXPECT_LT(mmdec_synthesize(c, 0, 65537, &p), 0);
      EXPECT_NE(std::string(mmdec_last_error(c)).find("exceeds 65536"), std::string::npos);
    } else {
      EXPECT_LT(r, 0);
      EXPECT_NE(std::string(mmdec_last_error(c)).find("exceeds 65536"), std::string::npos)
          << mmdec_last_error(c);
    }
    mmdec_close(&c);
  }
}

// A sequence of museum renders along `camera`, encoded.
std::vector<std::uint8_t> encode_museum(std::size_t frames, mm::scene::RenderSettings render,
                                        const std::function<mm::Camera(std::size_t)>& camera,
                                        const mm::enc::SequenceSettings& settings,
                                        mm::enc::SequenceStats& stats) {
  mm::enc::FrameSource src;
  src.frame_count = frames;
  src.width = render.width;
  src.height = render.height;
  src.camera = camera;
  src.load = [&](std::size_t i, mm::RgbImage& c, mm::DepthImage& d) {
    auto f = mm::scene::render_museum(camera(i), render);
    c = std::move(f.color);
    d = std::move(f.depth);
  };
  return mm::enc::encode_sequence(src, settings, stats);
}

// mmdec_open with the default settings; null (and a failure) if it fails.
MmdecContext* open_whole(const std::vector<std::uint8_t>& bytes) {
  MmdecSettings s;
  mmdec_default_settings(&s);
  MmdecContext* c = nullptr;
  if (mmdec_open(&c, bytes.data(), bytes.size(), &s) != 0) {
    ADD_FAILURE() << mmdec_last_error(c);
    mmdec_close(&c);
  }
  return c;
}

TEST(Stress, Frame10000DecodesAsFrame10) {
  // A slow sway whose camera repeats every 9990 frames; keyframes every 9.
  // Frame 10,000 has frame 10's camera and keyframes, so any drift (in t, in
  // indices, in caches) would show as a difference.
  constexpr int kFrames = 10009, kW = 32, kH = 24;  // frame 10,000 is followed by 8 more
  auto camera = [](std::size_t i) {
    const double s = double(i % 9990) / 9990.0;
    mm::Camera c = camera_at({0.5 * std::sin(2 * std::numbers::pi * s), 1.5, 1.5}, 60, kW, kH);
    return c;
  };
  mm::enc::SequenceSettings settings;
  settings.keyint = 9;
  settings.keyframe.zstd_level = 3;
  mm::enc::SequenceStats stats;
  const auto bytes = encode_museum(kFrames, {kW, kH, 1, 1}, camera, settings, stats);
  MmdecContext* c = open_whole(bytes);
  ASSERT_NE(c, nullptr);
  auto decode = [&](std::uint32_t i) {
    MmdecPicture p;
    EXPECT_EQ(mmdec_decode_frame(c, i, &p), 0) << mmdec_last_error(c);
    std::vector<std::uint8_t> v(p.data, p.data + std::size_t(p.height) * std::size_t(p.stride));
    mmdec_picture_unref(&p);
    return v;
  };
  const auto f10 = decode(10), f10000 = decode(10000);
  mmdec_close(&c);
  std::printf("%d frames, %zu keyframes, %zu bytes\n", kFrames, stats.keyframes, bytes.size());
  EXPECT_EQ(f10, f10000);
}

TEST(Stress, OneByOneFramesEncodeAndDecode) {
  // A 1 x 1 sequence: every block is the whole frame, every hole has no
  // neighbour. Keyframes are lossless, so they must come back exactly; an
  // in-between must lie within the range of the two keyframes around it
  // (it is a blend of their one pixel, or a copy of one).
  constexpr int kFrames = 9;
  auto camera = [](std::size_t i) { return camera_at({-0.3 + 0.05 * double(i), 1.5, 1.5}, 60, 1, 1); };
  mm::enc::SequenceSettings settings;
  settings.keyint = 4;
  mm::enc::SequenceStats stats;
  const auto bytes = encode_museum(kFrames, {1, 1, 1, 0}, camera, settings, stats);
  MmdecContext* c = open_whole(bytes);
  ASSERT_NE(c, nullptr);
  std::vector<std::array<std::uint8_t, 3>> got(kFrames);
  for (int i = 0; i < kFrames; ++i) {
    MmdecPicture p;
    ASSERT_EQ(mmdec_decode_frame(c, std::uint32_t(i), &p), 0) << mmdec_last_error(c);
    ASSERT_EQ(p.width, 1u);
    ASSERT_EQ(p.height, 1u);
    std::copy_n(p.data, 3, got[std::size_t(i)].begin());
    mmdec_picture_unref(&p);
  }
  mmdec_close(&c);
  int worst = 0;
  for (int i = 0; i < kFrames; ++i) {
    const auto truth = mm::scene::render_museum(camera(std::size_t(i)), {1, 1, 1, 0}).color;
    const int k0 = i / 4 * 4, k1 = std::min(k0 + 4, kFrames - 1);
    for (int ch = 0; ch < 3; ++ch) {
      const int v = got[std::size_t(i)][std::size_t(ch)];
      worst = std::max(worst, std::abs(v - int(truth.at(0, 0)[ch])));
      if (i % 4 == 0) {
        EXPECT_EQ(v, int(truth.at(0, 0)[ch])) << "keyframe " << i;
      } else {
        const int a = got[std::size_t(k0)][std::size_t(ch)], b = got[std::size_t(k1)][std::size_t(ch)];
        EXPECT_GE(v, std::min(a, b)) << "frame " << i;
        EXPECT_LE(v, std::max(a, b)) << "frame " << i;
      }
    }
  }
  std::printf("1x1: %d frames, %zu keyframes, %zu bytes, largest error against the render %d\n", kFrames,
              stats.keyframes, bytes.size(), worst);
}

// Decodes every frame of `bytes` as RGB rows (null context: a failure).
std::vector<std::vector<std::uint8_t>> decode_all(const std::vector<std::uint8_t>& bytes,
                                                  std::size_t frames) {
  std::vector<std::vector<std::uint8_t>> out;
  MmdecContext* c = open_whole(bytes);
  if (!c) return out;
  for (std::size_t i = 0; i < frames; ++i) {
    MmdecPicture p;
    if (mmdec_decode_frame(c, std::uint32_t(i), &p) != 0) {
      ADD_FAILURE() << "frame " << i << ": " << mmdec_last_error(c);
      break;
    }
    std::vector<std::uint8_t> rgb;
    for (std::uint32_t y = 0; y < p.height; ++y)
      rgb.insert(rgb.end(), p.data + std::size_t(y) * p.stride,
                 p.data + std::size_t(y) * p.stride + 3 * std::size_t(p.width));
    out.push_back(std::move(rgb));
    mmdec_picture_unref(&p);
  }
  mmdec_close(&c);
  return out;
}

TEST(Stress, OnePixelWideAndOnePixelTallSequences) {
  // A 1 x 64 column and a 64 x 1 row, the camera sliding along them: every
  // block is clipped to one pixel across and every hole has neighbours on
  // one axis only. Lossless keyframes come back exactly, and the in-betweens
  // (quadtree blocks moved along the strip) beat repeating a keyframe.
  for (const auto& [strip_w, strip_h] : {std::pair{1, 64}, std::pair{64, 1}}) {
    const int w = strip_w, h = strip_h;
    constexpr int kFrames = 9;
    const glm::dvec3 step = w == 1 ? glm::dvec3(0, 0.05, 0) : glm::dvec3(0.05, 0, 0);
    auto camera = [&](std::size_t i) {
      return camera_at(glm::dvec3(-0.3, 1.5, 1.5) + step * double(i), 40, std::max(w, h), std::max(w, h));
    };
    auto strip_camera = [&](std::size_t i) {
      mm::Camera c = camera(i);
      c.k.cx = 0.5 * w;
      c.k.cy = 0.5 * h;
      return c;
    };
    mm::enc::SequenceSettings settings;
    settings.keyint = 4;
    settings.keyframe.lossless = true;
    mm::enc::SequenceStats stats;
    const auto bytes = encode_museum(kFrames, {w, h, 1, 0}, strip_camera, settings, stats);
    const auto got = decode_all(bytes, kFrames);
    ASSERT_EQ(got.size(), std::size_t(kFrames)) << w << "x" << h;
    mm::analysis::PsnrAccumulator codec, repeat;
    for (int i = 0; i < kFrames; ++i) {
      const mm::RgbImage truth = mm::scene::render_museum(strip_camera(std::size_t(i)), {w, h, 1, 0}).color;
      ASSERT_EQ(got[std::size_t(i)].size(), truth.pixels.size());
      if (i % 4 == 0) {
        EXPECT_EQ(got[std::size_t(i)], truth.pixels) << w << "x" << h << " keyframe " << i;
        continue;
      }
      // The keyframe a player would repeat: the nearer one.
      const int key = i % 4 < 2 ? i / 4 * 4 : i / 4 * 4 + 4;
      mm::RgbImage decoded(w, h), repeated(w, h);
      decoded.pixels = got[std::size_t(i)];
      repeated.pixels = got[std::size_t(key)];
      codec.add(mm::analysis::psnr(decoded, truth));
      repeat.add(mm::analysis::psnr(repeated, truth));
    }
    std::printf("%dx%d: %zu keyframes, %zu bytes, in-betweens %.2f dB, repeat %.2f dB\n", w, h,
                stats.keyframes, bytes.size(), codec.total().rgb, repeat.total().rgb);
    EXPECT_GE(codec.total().rgb, repeat.total().rgb + 1.0) << w << "x" << h;
  }
}

TEST(Stress, EveryFrameAKeyframe) {
  // --keyint 1: arcs with no frame between their keyframes. Every face is
  // still coded (its blocks serve views between the keyframes), and every
  // frame decodes exactly as rendered.
  constexpr int kFrames = 12, kW = 48, kH = 32;
  auto camera = [](std::size_t i) { return camera_at({-0.3 + 0.04 * double(i), 1.5, 1.5}, 60, kW, kH); };
  mm::enc::SequenceSettings settings;
  settings.keyint = 1;
  settings.keyframe.lossless = true;
  mm::enc::SequenceStats stats;
  const auto bytes = encode_museum(kFrames, {kW, kH, 1, 0}, camera, settings, stats);
  EXPECT_EQ(stats.keyframes, std::size_t(kFrames));
  EXPECT_EQ(stats.faces, std::size_t(kFrames - 1));
  const auto got = decode_all(bytes, kFrames);
  ASSERT_EQ(got.size(), std::size_t(kFrames));
  for (int i = 0; i < kFrames; ++i)
    EXPECT_EQ(got[std::size_t(i)],
              mm::scene::render_museum(camera(std::size_t(i)), {kW, kH, 1, 0}).color.pixels)
        << "frame " << i;
  // A view halfway between two keyframes still synthesises from the face.
  MmdecContext* c = open_whole(bytes);
  ASSERT_NE(c, nullptr);
  MmdecPicture p;
  EXPECT_EQ(mmdec_synthesize(c, 5, 32768, &p), 0) << mmdec_last_error(c);
  mmdec_picture_unref(&p);
  mmdec_close(&c);
  std::printf("keyint 1: %zu keyframes, %zu faces, %zu blocks, %zu bytes\n", stats.keyframes, stats.faces,
              stats.blocks, bytes.size());
}

TEST(Stress, An8192x8192FrameDecodesWithinTheStatedMemory) {
  constexpr int kSize = 8192;
  mm::RgbImage a(kSize, kSize), b(kSize, kSize);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      std::uint8_t* p = a.at(x, y);
      p[0] = std::uint8_t(x >> 5);
      p[1] = std::uint8_t(y >> 5);
      p[2] = std::uint8_t((x ^ y) >> 6);
      std::copy_n(p, 3, b.at(x, y));
    }
  mm::bs::SequenceHeader h;
  h.width = h.height = kSize;
  h.frame_count = 3;
  h.node_count = 2;
  h.face_count = 1;
  mm::bs::StreamWriter w(h);
  mm::enc::KeyframeSettings ks;
  ks.zstd_level = 1;
  for (std::uint32_t i = 0; i < 2; ++i) {
    mm::bs::Node n;
    n.node_id = i;
    n.frame_index = i * 2;
    const auto coded = mm::enc::encode_keyframe(i ? b : a, ks);
    n.keyframe_codec = coded.codec;
    n.payload = coded.payload;
    w.node(n);
  }
  a = b = mm::RgbImage();
  // 256-pixel blocks of both sources, further apart the further right.
  mm::bs::Face f;
  f.max_block_log2 = 8;
  f.node_ids = {0, 1, 0};
  for (std::uint8_t s = 0; s < 2; ++s)
    for (int y = 0; y < kSize; y += 256)
      for (int x = 0; x < kSize; x += 256) {
        mm::bs::Block blk;
        blk.x = std::uint16_t(x);
        blk.y = std::uint16_t(y);
        blk.size_log2 = 8;
        blk.source = s;
        blk.linear_x = (x / 256) * 32;  // both sources spread apart: cracks to fill
        blk.disparity = std::uint16_t(1000 + y / 8);
        f.blocks.push_back(blk);
      }
  w.face(f);
  w.frame(mm::bs::node_frame(0, 0));
  w.frame(mm::bs::face_frame(1, 0, 32768));
  w.frame(mm::bs::node_frame(2, 1));
  const auto bytes = w.finish();

  const std::size_t before = g_heap_bytes.load();
  g_heap_peak = before;
  MmdecSettings s;
  mmdec_default_settings(&s);
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open(&c, bytes.data(), bytes.size(), &s), 0) << mmdec_last_error(c);
  MmdecPicture p;
  ASSERT_EQ(mmdec_decode_frame(c, 1, &p), 0) << mmdec_last_error(c);
  EXPECT_EQ(p.width, std::uint32_t(kSize));
  mmdec_picture_unref(&p);
  mmdec_close(&c);
  const double grown_bytes_per_pixel = double(g_heap_peak.load() - before) / (double(kSize) * kSize);
  std::printf("8192x8192 in-between: the decoder's heap peaked at %.1f bytes per pixel (%zu-byte stream)\n",
              grown_bytes_per_pixel, bytes.size());
  // spec.md states the decoder needs at most 64 bytes per pixel.
  EXPECT_LE(grown_bytes_per_pixel, 64.0);
}

}  // namespace
