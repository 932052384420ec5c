// Checks mmscene's output conventions end to end: render a sequence to files,
// read it back with the encoder's reader, and reproject frame 0's pixels into
// frame 1 with perspective maths written here from the stated convention
// (not from mm/camera.h, so a shared mistake cannot hide). A flipped axis, a
// transposed matrix or a half-pixel shift anywhere in the chain fails it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "input/sequence_reader.h"
#include "scene_writer/scene_writer.h"

namespace {

namespace fs = std::filesystem;

struct Stats {
  int visible = 0;            // pixels whose surface point is visible in frame 1
  int within_one_pixel = 0;   // same colour within 1 px of the landing point
  int at_landing_pixel = 0;   // same colour at the very pixel it lands in
  double bilinear_error = 0;  // sum of mean |colour difference| against b sampled bilinearly
};

// b's colour at continuous position (u, v): pixel centres sit at +0.5.
double sample_bilinear(const mm::RgbImage& img, double u, double v, int c) {
  const double x = u - 0.5, y = v - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int xx, int yy) { return double(img.at(xx, yy)[c]); };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

constexpr int kColourTolerance = 10;  // per channel, 8-bit

bool same_colour(const std::uint8_t* a, const std::uint8_t* b) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(int(a[c]) - int(b[c])) > kColourTolerance) return false;
  return true;
}

// Reprojects every pixel centre of frame a into frame b, with an optional
// deliberate error `shift_u` (in pixels) to prove the measure is sensitive.
Stats reproject(const mm::input::SequenceInfo& seq, const mm::input::FrameData& a,
                const mm::input::FrameData& b, size_t ia, size_t ib, double shift_u = 0.0) {
  const mm::Camera& ca = seq.frames[ia].camera;
  const mm::Camera& cb = seq.frames[ib].camera;
  const glm::dmat4 b_from_world = glm::inverse(cb.cam_to_world);
  Stats s;
  for (int y = 0; y < seq.height; ++y) {
    for (int x = 0; x < seq.width; ++x) {
      const double z = a.depth.at(x, y);
      if (!std::isfinite(z)) continue;
      // Pixel centre -> camera space (x right, y up, looking down -z) -> world.
      const double u = x + 0.5, v = y + 0.5;
      const glm::dvec4 cam((u - ca.k.cx) * z / ca.k.fx, (ca.k.cy - v) * z / ca.k.fy, -z, 1.0);
      const glm::dvec4 pb = b_from_world * (ca.cam_to_world * cam);
      const double zb = -pb.z;
      if (zb <= 0) continue;
      const double ub = cb.k.cx + cb.k.fx * pb.x / zb + shift_u;
      const double vb = cb.k.cy - cb.k.fy * pb.y / zb;
      const int xb = int(std::floor(ub)), yb = int(std::floor(vb));
      if (xb < 1 || yb < 1 || xb >= seq.width - 1 || yb >= seq.height - 1) continue;
      // Visible in b: b's depth there agrees (0.5%), i.e. nothing in front.
      if (std::abs(b.depth.at(xb, yb) - zb) > 0.005 * zb) continue;
      ++s.visible;
      const std::uint8_t* colour = a.color.at(x, y);
      if (same_colour(colour, b.color.at(xb, yb))) ++s.at_landing_pixel;
      for (int c = 0; c < 3; ++c)
        s.bilinear_error += std::abs(colour[c] - sample_bilinear(b.color, ub, vb, c)) / 3;
      bool found = false;
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dx = -1; dx <= 1 && !found; ++dx) found = same_colour(colour, b.color.at(xb + dx, yb + dy));
      if (found) ++s.within_one_pixel;
    }
  }
  return s;
}

class SceneReprojection : public ::testing::TestWithParam<const char*> {};

TEST_P(SceneReprojection, VisiblePixelsLandOnTheirOwnColour) {
  const std::string name = GetParam();
  const fs::path dir = fs::path(MM_TEST_TMPDIR) / ("reprojection_" + name);
  fs::remove_all(dir);
  mm::scene::SequenceSettings settings;
  settings.path = *mm::scene::parse_path_kind(name);
  settings.frames = 9;  // consecutive frames 5-25 px apart: real parallax and occlusion
  settings.render = {640, 360, 1, 0};
  mm::scene::write_sequence(dir, settings);

  const mm::input::SequenceInfo seq = mm::input::read_sequence(dir / "transforms.json");
  ASSERT_EQ(seq.frames.size(), 9u);
  const mm::input::FrameData f0 = mm::input::load_frame(seq, 0);
  const mm::input::FrameData f1 = mm::input::load_frame(seq, 1);

  const Stats s = reproject(seq, f0, f1, 0, 1);
  const double visible_share = double(s.visible) / (seq.width * seq.height);
  const double near_share = double(s.within_one_pixel) / s.visible;
  const double exact_share = double(s.at_landing_pixel) / s.visible;
  const double bilinear_error = s.bilinear_error / s.visible;
  std::printf(
      "%s: visible %.1f%%, same colour within 1 px %.2f%%, at the landing pixel %.2f%%, "
      "mean error against bilinear %.2f\n",
      name.c_str(), 100 * visible_share, 100 * near_share, 100 * exact_share, bilinear_error);
  // Most of the frame stays visible; if not, the depth or the poses are wrong.
  EXPECT_GT(visible_share, 0.6);
  EXPECT_GE(near_share, 0.98);

  // A half-pixel error must be visible to this measure, or it is not strict.
  const Stats shifted = reproject(seq, f0, f1, 0, 1, 0.5);
  const double shifted_exact = double(shifted.at_landing_pixel) / shifted.visible;
  const double shifted_error = shifted.bilinear_error / shifted.visible;
  std::printf("%s: with a deliberate +0.5 px error: at the landing pixel %.2f%%, mean error %.2f\n",
              name.c_str(), 100 * shifted_exact, shifted_error);
  EXPECT_GT(exact_share - shifted_exact, 0.015);
  EXPECT_GT(shifted_error, 1.2 * bilinear_error);
}

INSTANTIATE_TEST_SUITE_P(Paths, SceneReprojection, ::testing::Values("slide", "orbit", "dolly"));

}  // namespace
