// The codec's core on mmscene sequences, whose true frames and depths are
// known, so every in-between can be judged: exactness on a slide,
// priority against a Z-buffer, holes, quadratic terms, the quadtree knob and
// in-between quality against the references.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "mm/analysis/metrics.h"
#include "mm/analysis/reference.h"
#include "mm/core/synthesize.h"
#include "mm/encoder/arc_encoder.h"
#include "mm/encoder/correspondence.h"
#include "museum_arc.h"
#include "position_error.h"

namespace {

using mm::testing::MuseumArc;

constexpr int kWidth = 640, kHeight = 360;

// Keyframes 8 frames apart on a 60-frame path, rendered once per test binary.
const MuseumArc& arc_of(const std::string& path, int path_frames = 60, int spacing = 8) {
  static std::map<std::string, MuseumArc> cache;
  const std::string key = path + "/" + std::to_string(path_frames) + "/" + std::to_string(spacing);
  auto it = cache.find(key);
  if (it == cache.end())
    it = cache
             .emplace(key, mm::testing::render_museum_arc(*mm::scene::parse_path_kind(path), path_frames, 0,
                                                          spacing, kWidth, kHeight))
             .first;
  return it->second;
}

struct Quality {
  double codec = 0, exact = 0, repeat = 0;
};

// Mean in-between PSNR (from the summed squared error of all in-betweens).
Quality in_between_quality(const MuseumArc& arc, const mm::enc::ArcEncoding& enc,
                           mm::core::Resampling resampling = mm::core::Resampling::nearest) {
  mm::analysis::PsnrAccumulator codec, exact, repeat;
  const mm::RgbImage* sources[2] = {&arc.frames.front().color, &arc.frames.back().color};
  const int spacing = int(arc.frames.size()) - 1;
  mm::core::SynthesisScratch scratch;
  mm::core::SynthesisOptions options;
  options.resampling = resampling;
  for (int k = 1; k < spacing; ++k) {
    const mm::RgbImage& truth = arc.frames[std::size_t(k)].color;
    const std::uint32_t t = enc.t[std::size_t(k - 1)];
    mm::RgbImage out;
    const auto* exact_params = enc.face.motion_model == 1 ? &enc.projective[std::size_t(k - 1)] : nullptr;
    mm::core::synthesize(enc.face, sources, mm::core::face_params(enc.face, t, exact_params), options,
                         scratch, out);
    codec.add(mm::analysis::psnr(out, truth));
    exact.add(mm::analysis::psnr(
        mm::analysis::exact_reprojection(arc.a(), arc.b(), arc.cameras[std::size_t(k)], t).image, truth));
    repeat.add(mm::analysis::psnr(2 * k <= spacing ? *sources[0] : *sources[1], truth));
  }
  return {codec.total().rgb, exact.total().rgb, repeat.total().rgb};
}

std::vector<mm::Camera> with_far_key(const MuseumArc& arc, int source) {
  std::vector<mm::Camera> targets = arc.inbetween();
  targets.push_back(source == 0 ? arc.cameras.back() : arc.cameras.front());
  return targets;
}

TEST(CoreScene, SlideLinearOffsetsEqualExactReprojection) {
  const MuseumArc& arc = arc_of("slide");
  mm::enc::ArcSettings settings;
  settings.threshold_px = 0;  // per-pixel morph maps
  const mm::enc::ArcEncoding enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), settings);
  EXPECT_EQ(enc.stats.quadratic_blocks, 0u) << "a slide is linear in t";
  // A slide at constant speed: t is the frame's place between the keys.
  for (std::size_t k = 0; k < enc.t.size(); ++k)
    EXPECT_NEAR(double(enc.t[k]), double(k + 1) / 8.0 * 65536.0, 1.0) << "frame " << k + 1;
  for (int source = 0; source < 2; ++source) {
    const auto tracks = mm::enc::track_pixels(source == 0 ? arc.a() : arc.b(), with_far_key(arc, source));
    const mm::testing::PositionErrors e = mm::testing::position_errors(enc.face, source, tracks, enc.t);
    std::printf("slide source %d: %zu positions, max error %.4f px, untracked %zu\n", source, e.errors.size(),
                e.max(), e.untracked);
    EXPECT_LE(e.max(), 1.0 / 16) << "source " << source;
  }
}

TEST(CoreScene, PriorityOrderMatchesZBufferAt15DegreeKeySpacing) {
  // Orbit: 40 degrees over 9 frames, keys 3 apart = 15 degrees. Slide: the
  // same 1.25 m baseline-to-distance as that orbit at 5 m.
  for (const auto& [path, frames, spacing] : {std::tuple{"orbit", 9, 3}, std::tuple{"slide", 9, 5}}) {
    const MuseumArc& arc = arc_of(path, frames, spacing);
    const mm::enc::ArcEncoding enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), {});
    std::printf("%s: %zu blocks, %zu pixels differ from a Z-buffer over %d in-between frames\n", path,
                enc.face.blocks.size(), enc.stats.priority_violations, spacing - 1);
    EXPECT_EQ(enc.stats.priority_violations, 0u) << path;
  }
}

TEST(CoreScene, TwoSourcesLeaveFewerHolesAndTheFillLeavesNone) {
  const MuseumArc& arc = arc_of("orbit");
  const mm::enc::ArcEncoding enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), {});
  mm::bs::Face only_a = enc.face;
  std::erase_if(only_a.blocks, [](const mm::bs::Block& b) { return b.source != 0; });
  const mm::RgbImage* sources[2] = {&arc.frames.front().color, &arc.frames.back().color};
  mm::core::SynthesisScratch scratch;
  for (std::size_t k = 0; k < enc.t.size(); ++k) {
    const auto params = mm::core::arc_params(enc.t[k]);
    mm::RgbImage out;
    const auto one = mm::core::synthesize(only_a, sources, params, {}, scratch, out);
    const auto two = mm::core::synthesize(enc.face, sources, params, {}, scratch, out);
    EXPECT_LT(two.uncovered, one.uncovered) << "frame " << k + 1;
    for (std::uint8_t c : scratch.canvas.coverage()) ASSERT_EQ(c, 1) << "an uncovered pixel after the fill";
    if (k == 3)
      std::printf("orbit frame 4: uncovered %zu from one source, %zu from two, 0 after the fill\n",
                  one.uncovered, two.uncovered);
  }
}

TEST(CoreScene, QuadraticTermsLowerOrbitPositionError) {
  const MuseumArc& arc = arc_of("orbit", 60, 16);
  mm::enc::ArcSettings linear_only;
  linear_only.allow_quadratic = false;
  const auto lin = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), linear_only);
  const auto quad = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), {});
  EXPECT_EQ(lin.stats.quadratic_blocks, 0u);
  EXPECT_GT(quad.stats.quadratic_blocks, 0u);
  const auto tracks = mm::enc::track_pixels(arc.a(), with_far_key(arc, 0));
  const auto el = mm::testing::position_errors(lin.face, 0, tracks, lin.t);
  const auto eq = mm::testing::position_errors(quad.face, 0, tracks, quad.t);
  std::printf(
      "orbit, keys 16 apart: position error linear mean %.3f p95 %.3f, with quadratic mean %.3f p95 %.3f "
      "(%zu of %zu blocks quadratic)\n",
      el.mean(), el.percentile(0.95), eq.mean(), eq.percentile(0.95), quad.stats.quadratic_blocks,
      quad.face.blocks.size());
  EXPECT_LT(eq.mean(), el.mean());
  EXPECT_LT(eq.percentile(0.95), el.percentile(0.95));
}

TEST(CoreScene, CoarserThresholdGivesFewerBlocks) {
  for (const char* path : {"slide", "orbit"}) {
    const MuseumArc& arc = arc_of(path);
    mm::enc::ArcSettings one, two;
    one.threshold_px = 1;
    two.threshold_px = 2;
    const auto e1 = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), one);
    const auto e2 = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), two);
    const Quality q1 = in_between_quality(arc, e1), q2 = in_between_quality(arc, e2);
    std::printf("%s: 1 px: %.1f pixels per block, %.2f dB; 2 px: %.1f pixels per block, %.2f dB\n", path,
                1 / e1.stats.blocks_per_pixel(), q1.codec, 1 / e2.stats.blocks_per_pixel(), q2.codec);
    EXPECT_LT(e2.face.blocks.size(), e1.face.blocks.size()) << path;
  }
}

TEST(CoreScene, InBetweensBeatRepeatingTheNearestKeyframeBy8dB) {
  for (const char* path : {"slide", "orbit"}) {
    const MuseumArc& arc = arc_of(path);
    const auto enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), {});
    const Quality q = in_between_quality(arc, enc);
    std::printf("%s: in-betweens %.2f dB, repeating the nearest keyframe %.2f dB\n", path, q.codec, q.repeat);
    EXPECT_GE(q.codec, q.repeat + 8.0) << path;
  }
}

TEST(CoreScene, InBetweensWithin1dBOfExactReprojection) {
  for (const char* path : {"slide", "orbit", "dolly", "pan"}) {
    const MuseumArc& arc = arc_of(path);
    const auto enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), {});
    const Quality q = in_between_quality(arc, enc);
    const Quality qb = in_between_quality(arc, enc, mm::core::Resampling::bilinear);
    std::printf("%s: nearest %.2f dB, bilinear %.2f dB, exact reprojection %.2f dB\n", path, q.codec,
                qb.codec, q.exact);
    EXPECT_GE(q.codec, q.exact - 1.0) << path;
    EXPECT_GE(qb.codec, q.exact - 1.0) << path;
  }
}

TEST(CoreScene, ProjectiveModelKeepsACurvedWalkAtExactReprojectionQuality) {
  // Keys 16 frames apart on the walk: 8 degrees of turn and 0.5 m forward,
  // where polynomials in t fall behind.
  const MuseumArc& arc = arc_of("walk", 60, 16);
  mm::enc::ArcSettings trajectory, projective, automatic;
  projective.motion_model = 1;
  automatic.motion_model = -1;
  const auto et = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), trajectory);
  const auto ep = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), projective);
  const auto ea = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), automatic);
  ASSERT_EQ(ep.face.motion_model, 1);
  const Quality qt = in_between_quality(arc, et), qp = in_between_quality(arc, ep);
  std::printf(
      "walk, keys 16 apart: trajectories %.2f dB (model error %.3f px), projective %.2f dB (%.3f px), "
      "exact reprojection %.2f dB; %zu priority violations\n",
      qt.codec, et.stats.model_error_px[0], qp.codec, ep.stats.model_error_px[1], qp.exact,
      ep.stats.priority_violations);
  EXPECT_GE(qp.codec, qp.exact - 1.0);
  EXPECT_GE(qp.codec, qt.codec + 2.0);
  EXPECT_EQ(ea.face.motion_model, 1) << "auto must pick the closer model";
  EXPECT_EQ(ep.stats.priority_violations, 0u);
}

TEST(CoreScene, SkyAtInfinityAndAntiAliasedRendersStayCloseToExactReprojection) {
  // The open-ceiling museum: sky (depth +inf) above the walls, on the curved
  // walk; once point-sampled and once rendered with 3x3 supersampling.
  for (int supersample : {1, 3}) {
    const MuseumArc arc =
        mm::testing::render_museum_arc(mm::scene::PathKind::walk, 60, 20, 8, 320, 180, supersample, true);
    std::size_t sky = 0;
    for (float d : arc.frames[0].depth.values) sky += std::isinf(d);
    ASSERT_GT(sky, 1000u) << "the sky must be in view";
    mm::enc::ArcSettings settings;
    settings.motion_model = -1;
    const auto enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), settings);
    const Quality q = in_between_quality(arc, enc, mm::core::Resampling::bilinear);
    std::printf(
        "walk with sky, supersample %d: %zu sky pixels, in-betweens %.2f dB, exact reprojection %.2f dB, "
        "repeat %.2f dB\n",
        supersample, sky, q.codec, q.exact, q.repeat);
    EXPECT_GE(q.codec, q.exact - 1.0);
    EXPECT_GE(q.codec, q.repeat + 5.0);
  }
}

TEST(CoreScene, StillCameraSendsNoBlocksAndDecodesToTheKeyframe) {
  const MuseumArc& arc = arc_of("static", 60, 4);
  const auto enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), {});
  EXPECT_TRUE(enc.stats.still);
  EXPECT_TRUE(enc.face.blocks.empty());
  const mm::RgbImage* sources[2] = {&arc.frames.front().color, &arc.frames.back().color};
  mm::core::SynthesisScratch scratch;
  mm::RgbImage out;
  const auto stats =
      mm::core::synthesize(enc.face, sources, mm::core::arc_params(enc.t[1]), {}, scratch, out);
  EXPECT_TRUE(stats.copied);
  EXPECT_EQ(out.pixels, arc.frames[2].color.pixels);
}

TEST(CoreScene, FrameWithoutHolesSkipsTheFill) {
  const MuseumArc& arc = arc_of("slide");
  const auto enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), {});
  const mm::RgbImage* sources[2] = {&arc.frames.front().color, &arc.frames.back().color};
  mm::core::SynthesisScratch scratch;
  mm::RgbImage out;
  // At t = 0 source 0's blocks sit where they came from and cover the frame.
  const auto at_key = mm::core::synthesize(enc.face, sources, mm::core::arc_params(0), {}, scratch, out);
  EXPECT_EQ(at_key.uncovered, 0u);
  EXPECT_EQ(at_key.fill.rounds, 0u);
  const auto between =
      mm::core::synthesize(enc.face, sources, mm::core::arc_params(enc.t[3]), {}, scratch, out);
  if (between.uncovered > 0) {
    EXPECT_GT(between.fill.rounds, 0u);
  }
}

TEST(CoreScene, LinearBlocksCarryNoQuadraticTerm) {
  const MuseumArc& arc = arc_of("orbit");
  const auto enc = mm::enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), {});
  std::size_t quadratic = 0;
  for (const mm::bs::Block& b : enc.face.blocks) {
    if (b.has_quadratic) {
      ++quadratic;
    } else {
      EXPECT_EQ(b.quadratic_x, 0);
      EXPECT_EQ(b.quadratic_y, 0);
    }
  }
  EXPECT_EQ(quadratic, enc.stats.quadratic_blocks);
  EXPECT_LT(quadratic, enc.face.blocks.size() / 2) << "most orbit blocks should need no quadratic term";
}

}  // namespace
