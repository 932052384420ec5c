// Views of any camera (mmdec_synthesize_camera, docs/api.md): at a coded
// frame's own camera the view must come within the params' rounding of the
// frame's decode, on a path and inside a lattice's triangles; a camera off
// the path is served from the nearest face; bad cameras are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "mm/analysis/metrics.h"
#include "mm/encoder/lattice_encoder.h"
#include "mm/encoder/sequence_encoder.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"
#include "mmdec/mmdec.h"
#include "museum_lattice.h"
#include "museum_source.h"

namespace {

MmdecCamera camera_of(const mm::Camera& c) {
  MmdecCamera m;
  m.fx = c.k.fx;
  m.fy = c.k.fy;
  m.cx = c.k.cx;
  m.cy = c.k.cy;
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 4; ++col) m.cam_to_world[4 * r + col] = c.cam_to_world[col][r];
  return m;
}

mm::RgbImage image_of(const MmdecPicture& p) {
  mm::RgbImage img(int(p.width), int(p.height));
  for (std::uint32_t y = 0; y < p.height; ++y)
    std::memcpy(img.pixels.data() + std::size_t(y) * p.width * 3, p.data + std::ptrdiff_t(y) * p.stride,
                std::size_t(p.width) * 3);
  return img;
}

// The decode of frame i and the view of camera `cam`, and where it was placed.
struct Pair {
  mm::RgbImage frame, view;
  MmdecViewPlace place{};
};

Pair decode_and_view(MmdecContext* c, std::uint32_t i, const mm::Camera& cam) {
  Pair out;
  MmdecPicture p;
  EXPECT_EQ(mmdec_decode_frame(c, i, &p), 0) << mmdec_last_error(c);
  out.frame = image_of(p);
  mmdec_picture_unref(&p);
  const MmdecCamera m = camera_of(cam);
  EXPECT_EQ(mmdec_synthesize_camera(c, &m, &p, &out.place), 0) << mmdec_last_error(c);
  out.view = image_of(p);
  mmdec_picture_unref(&p);
  return out;
}

TEST(CameraView, AtAPathFramesCameraTheViewIsThatFrame) {
  const auto seq = mm::testing::render_museum_sequence(mm::scene::PathKind::orbit, 40, 17, 96, 64);
  mm::enc::SequenceSettings s;
  s.keyint = 8;
  s.keyframe.lossless = true;
  mm::enc::SequenceStats stats;
  const std::vector<std::uint8_t> bytes = mm::enc::encode_sequence(seq->source(), s, stats);
  MmdecSettings ds;
  mmdec_default_settings(&ds);
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open(&c, bytes.data(), bytes.size(), &ds), 0);
  double worst = 1e9;
  for (std::uint32_t i = 0; i < 17; ++i) {
    const Pair p = decode_and_view(c, i, seq->cameras[i]);
    MmdecFrameInfo fi;
    ASSERT_EQ(mmdec_get_frame_info(c, i, &fi), 0);
    if (i % 8 != 0) {
      EXPECT_EQ(p.place.face_id, i / 8) << i;
      EXPECT_NEAR(double(p.place.t), (i % 8) / 8.0 * 65536, 65536 * 0.02) << i;
    }
    EXPECT_LT(p.place.distance, 0.05) << i;
    const double db = mm::analysis::psnr(p.view, p.frame).rgb;
    worst = std::min(worst, db);
    EXPECT_GE(db, 40.0) << "frame " << i;
    if (i % 8 == 0) {
      EXPECT_EQ(p.view.pixels, p.frame.pixels) << "a node's own camera must see the node, frame " << i;
    }
  }
  std::printf("orbit: the views at the frames' cameras are within %.2f dB of the frames\n", worst);
  // Off the path: served from the nearest point of the nearest arc.
  mm::Camera off = seq->cameras[4];
  off.cam_to_world[3] += glm::dvec4(0, 0.5, 0, 0);
  MmdecCamera m = camera_of(off);
  MmdecPicture p;
  MmdecViewPlace place;
  ASSERT_EQ(mmdec_synthesize_camera(c, &m, &p, &place), 0) << mmdec_last_error(c);
  EXPECT_EQ(place.face_id, 0u);
  EXPECT_GT(place.distance, 0.4);
  mmdec_picture_unref(&p);
  // Cameras that are not pinhole cameras with a rigid pose.
  m = camera_of(seq->cameras[3]);
  m.fx = 0;
  EXPECT_EQ(mmdec_synthesize_camera(c, &m, &p, nullptr), MMDEC_ERR(EINVAL));
  m = camera_of(seq->cameras[3]);
  m.cam_to_world[0] = 2;  // a scale, not a rotation
  EXPECT_EQ(mmdec_synthesize_camera(c, &m, &p, nullptr), MMDEC_ERR(EINVAL));
  m.cam_to_world[0] = NAN;
  EXPECT_EQ(mmdec_synthesize_camera(c, &m, &p, nullptr), MMDEC_ERR(EINVAL));
  EXPECT_EQ(mmdec_synthesize_camera(c, nullptr, &p, nullptr), MMDEC_ERR(EINVAL));
  mmdec_close(&c);
}

TEST(CameraView, InsideALatticeTheViewIsTheFrameThere) {
  const mm::testing::MuseumLattice l = mm::testing::render_museum_lattice(5, 3, 96, 64);
  const std::vector<mm::Camera>& cams = l.cameras;
  mm::enc::LatticeSettings settings;
  settings.step = 2;
  mm::enc::LatticeStats stats;
  const std::vector<std::uint8_t> bytes = mm::enc::encode_lattice(l.source(), settings, stats);
  MmdecSettings ds;
  mmdec_default_settings(&ds);
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open(&c, bytes.data(), bytes.size(), &ds), 0);
  double worst = 1e9;
  int interior = 0;
  for (std::uint32_t i = 0; i < l.frames.size(); ++i) {
    const Pair p = decode_and_view(c, i, cams[i]);
    EXPECT_LT(p.place.distance, 1e-6) << i;  // the grid's cameras lie in the lattice's plane
    interior += p.place.t2 > 0 && p.place.t > 0;
    const double db = mm::analysis::psnr(p.view, p.frame).rgb;
    worst = std::min(worst, db);
    EXPECT_GE(db, 40.0) << "frame " << i;
  }
  EXPECT_GT(interior, 0);  // some views are inside triangles, not on their edges
  if (std::isinf(worst) || worst >= 1e9)
    std::printf("5x3 lattice: the views at the frames' cameras are the frames, byte for byte\n");
  else
    std::printf("5x3 lattice: the views at the frames' cameras are within %.2f dB of the frames\n", worst);
  mmdec_close(&c);
}

}  // namespace
