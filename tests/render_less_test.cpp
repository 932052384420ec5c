// Render less (issue 18): a sequence whose in-betweens were not rendered
// encodes without the encoder ever reading them; the masks of what morphing
// cannot make cover the pixels where the stream is far from a full render;
// and those pixels, rendered afterwards and sent, decode exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "decode_frames.h"
#include "mm/encoder/sequence_encoder.h"
#include "museum_source.h"

namespace {

using mm::RgbImage;
using mm::enc::MissingPixels;

constexpr int kWidth = 160, kHeight = 96, kFrames = 17, kSpacing = 8;

bool rendered(std::size_t f) {
  return f % kSpacing == 0;
}

struct Scene {
  std::shared_ptr<mm::testing::MuseumSequence> seq;
  mm::scene::RenderSettings render;
};

const Scene& walk_scene() {
  static const Scene scene = [] {
    Scene s;
    s.render = {kWidth, kHeight, 3, 0};  // anti-aliased, as real renders are
    s.seq = std::make_shared<mm::testing::MuseumSequence>();
    const auto poses = mm::scene::make_camera_path(mm::scene::PathKind::walk, 48);
    for (int i = 0; i < kFrames; ++i) {
      mm::Camera cam;
      cam.k = mm::scene::default_intrinsics(kWidth, kHeight);
      cam.cam_to_world = poses[std::size_t(i)].cam_to_world;
      s.seq->cameras.push_back(cam);
      s.seq->frames.push_back(mm::scene::render_museum(cam, s.render));
    }
    return s;
  }();
  return scene;
}

// The scene with only every kSpacing-th frame rendered; loading another one
// is an error the test sees.
mm::enc::FrameSource sparse_source(const Scene& scene) {
  mm::enc::FrameSource source = scene.seq->source();
  const auto load = source.load;
  source.load = [load](std::size_t f, RgbImage& c, mm::DepthImage& d) {
    if (!rendered(f)) throw std::logic_error("frame " + std::to_string(f) + " was loaded");
    load(f, c, d);
  };
  source.rendered = rendered;
  return source;
}

// mmenc's defaults for such a sequence: --keyint auto (the rendered frames
// become the keyframes) and lossy keyframes.
mm::enc::SequenceSettings sparse_settings() {
  mm::enc::SequenceSettings s;
  s.adaptive_keyframes = true;
  s.keyframe.lossless = false;
  return s;
}

struct Encoded {
  std::vector<std::uint8_t> bytes;
  mm::enc::SequenceStats stats;
  std::map<std::size_t, MissingPixels> missing;
  std::vector<RgbImage> frames;  // decoded
};

Encoded encode(const mm::enc::FrameSource& source, mm::enc::SequenceSettings settings) {
  Encoded e;
  settings.on_missing_pixels = [&e](std::size_t f, const MissingPixels& m) { e.missing[f] = m; };
  e.bytes = mm::enc::encode_sequence(source, settings, e.stats);
  std::string error;
  e.frames = mm::testing::decode_all_frames(e.bytes, error);
  EXPECT_EQ(error, "");
  return e;
}

int max_channel_difference(const RgbImage& a, const RgbImage& b, std::size_t p) {
  int d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(a.pixels[3 * p + c]) - int(b.pixels[3 * p + c])));
  return d;
}

TEST(RenderLess, FramesThatWereNotRenderedAreCamerasOnly) {
  const Scene& scene = walk_scene();
  const mm::enc::SequenceSettings settings = sparse_settings();
  const Encoded e = encode(sparse_source(scene), settings);
  EXPECT_EQ(e.stats.keyframe_indices, (std::vector<std::size_t>{0, 8, 16}));
  EXPECT_EQ(e.stats.rendered_frames, 3u);
  ASSERT_EQ(e.frames.size(), std::size_t(kFrames));
  // The encoder's PSNR is over the rendered frames alone: the keyframes.
  double sse = 0;
  for (std::size_t f = 0; f < e.frames.size(); f += kSpacing) {
    for (std::size_t i = 0; i < e.frames[f].pixels.size(); ++i) {
      const double d = double(e.frames[f].pixels[i]) - double(scene.seq->frames[f].color.pixels[i]);
      sse += d * d;
    }
  }
  const double psnr = 10.0 * std::log10(255.0 * 255.0 * 3.0 * kWidth * kHeight * 3.0 / sse);
  EXPECT_NEAR(e.stats.encoder_psnr, psnr, 1e-9);
  // Every unrendered in-between got a mask, and no rendered frame did.
  EXPECT_EQ(e.missing.size(), std::size_t(kFrames - 3));
  for (const auto& [f, m] : e.missing) EXPECT_FALSE(rendered(f)) << f;
}

TEST(RenderLess, KeyframesMustHaveBeenRendered) {
  const Scene& scene = walk_scene();
  mm::enc::SequenceSettings settings;
  settings.keyint = 4;  // frame 4 and 12 were not rendered
  mm::enc::SequenceStats stats;
  try {
    mm::enc::encode_sequence(sparse_source(scene), settings, stats);
    FAIL() << "keyframes that were not rendered were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frame 4, 12"), std::string::npos) << e.what();
  }
  settings.keyframes = {0, 8, 12, 16};
  EXPECT_THROW(mm::enc::encode_sequence(sparse_source(scene), settings, stats), std::invalid_argument);
  settings.keyframes = {0, 16};  // rendered, so accepted: frame 8 is then an in-between with a truth
  EXPECT_NO_THROW(mm::enc::encode_sequence(sparse_source(scene), settings, stats));
  EXPECT_EQ(stats.keyframes, 2u);
}

// How far the stream's in-betweens are from a full render where their masks
// say nothing (the planner missed them) and where they do.
struct MaskCoverage {
  std::size_t masked = 0, pixels = 0;
  std::size_t bad = 0, bad_masked = 0;  // off by more than kBound in some channel
  int worst_unmasked = 0;
};
constexpr int kBound = 48;

MaskCoverage coverage(const Scene& scene, const Encoded& e) {
  MaskCoverage c;
  for (const auto& [f, m] : e.missing) {
    const RgbImage& truth = scene.seq->frames[f].color;
    for (std::size_t p = 0; p < m.reasons.size(); ++p) {
      const int d = max_channel_difference(e.frames[f], truth, p);
      const bool masked = m.reasons[p] != 0;
      c.masked += masked;
      c.bad += d > kBound;
      c.bad_masked += d > kBound && masked;
      if (!masked) c.worst_unmasked = std::max(c.worst_unmasked, d);
      ++c.pixels;
    }
  }
  return c;
}

// Measured on this walk (160x96, supersample 3): the masks hold 4.2 % of the
// in-betweens' pixels and 60 % of those off by more than 48 levels; no pixel
// outside them is off by more than 146. What they miss is detail both
// keyframes show alike and the in-between samples differently (the checker
// ball, a thin rope): no rule that sees only the keyframes can find it.
TEST(RenderLess, MasksHoldThePixelsMorphingGetsWrong) {
  const Scene& scene = walk_scene();
  mm::enc::SequenceSettings settings = sparse_settings();
  const Encoded e = encode(sparse_source(scene), settings);
  const MaskCoverage c = coverage(scene, e);
  std::printf("masked %zu of %zu pixels; off by > %d: %zu, of them masked %zu; worst unmasked %d\n", c.masked,
              c.pixels, kBound, c.bad, c.bad_masked, c.worst_unmasked);
  ASSERT_GT(c.bad, 0u);  // the walk disoccludes: there is something to find
  EXPECT_GE(double(c.bad_masked), 0.5 * double(c.bad));
  EXPECT_LE(c.worst_unmasked, 160);
  EXPECT_LE(double(c.masked), 0.1 * double(c.pixels));  // not everything
  std::size_t total = 0, holes = 0;
  for (const auto& [f, m] : e.missing) total += m.total, holes += m.holes;
  EXPECT_EQ(e.stats.missing_pixels, total);
  EXPECT_GT(holes, 0u);
}

// With each in-between's depth from a cheap pass, the masks also hold the
// surfaces neither keyframe sees, found from geometry rather than from the
// codec's coverage. On this walk that adds pixels but none of those off by
// more than 48 levels: the codec's holes already hold the disocclusions.
TEST(RenderLess, DepthOfTheInBetweensFindsWhatNoKeyframeSees) {
  const Scene& scene = walk_scene();
  mm::enc::SequenceSettings settings = sparse_settings();
  const Encoded without = encode(sparse_source(scene), settings);
  mm::enc::FrameSource source = sparse_source(scene);
  source.depth_only = [&scene](std::size_t f, mm::DepthImage& depth) {
    depth = scene.seq->frames[f].depth;
    return true;
  };
  const Encoded with = encode(source, settings);
  const MaskCoverage a = coverage(scene, without), b = coverage(scene, with);
  std::size_t unseen = 0, unseen_and_hole = 0;
  for (const auto& [f, m] : with.missing) {
    unseen += m.unseen;
    for (std::uint8_t r : m.reasons)
      unseen_and_hole += (r & MissingPixels::kUnseen) && (r & MissingPixels::kHole);
    // The codec's own reasons are unchanged; depth only adds.
    for (std::size_t p = 0; p < m.reasons.size(); ++p)
      ASSERT_EQ(m.reasons[p] & 3, without.missing.at(f).reasons[p]) << "frame " << f << " pixel " << p;
  }
  std::printf(
      "with depth: masked %zu (%zu unseen, %zu of them holes too); off by > %d masked %zu of %zu; "
      "worst unmasked %d\n",
      b.masked, unseen, unseen_and_hole, kBound, b.bad_masked, b.bad, b.worst_unmasked);
  // Two independent judges of disocclusion, the codec's coverage and the
  // geometry, mostly agree (measured: 70 % of unseen pixels are holes).
  EXPECT_GT(unseen, 0u);
  EXPECT_GE(double(unseen_and_hole), 0.5 * double(unseen));
  EXPECT_GE(b.bad_masked, a.bad_masked);
  EXPECT_LE(b.worst_unmasked, a.worst_unmasked);
}

TEST(RenderLess, SentPixelsDecodeExactly) {
  const Scene& scene = walk_scene();
  mm::enc::SequenceSettings settings = sparse_settings();
  const Encoded first = encode(sparse_source(scene), settings);
  // Render the missing pixels, as mmscene --pixels would.
  std::map<std::size_t, mm::scene::RenderedFrame> sent;
  std::size_t pixels = 0;
  for (const auto& [f, m] : first.missing) {
    if (m.total == 0) continue;
    std::vector<std::uint8_t> mask(m.reasons.size());
    for (std::size_t p = 0; p < mask.size(); ++p) mask[p] = m.reasons[p] ? 255 : 0, pixels += mask[p] != 0;
    sent[f] = mm::scene::render_museum(scene.seq->cameras[f], scene.render, mask);
  }
  ASSERT_FALSE(sent.empty());
  mm::enc::FrameSource source = sparse_source(scene);
  source.sent_pixels = [&sent](std::size_t f, RgbImage& color, std::vector<std::uint8_t>& mask) {
    const auto it = sent.find(f);
    if (it == sent.end()) return false;
    color = it->second.color;
    mask = it->second.alpha;
    return true;
  };
  settings.exact_sent_pixels = true;
  const Encoded second = encode(source, settings);
  EXPECT_EQ(second.stats.sent_pixel_frames, sent.size());
  EXPECT_EQ(second.stats.sent_pixels, pixels);
  EXPECT_GT(second.stats.bytes_sent_pixels, 0u);
  // The same keyframes and synthesis: the masks do not change.
  for (const auto& [f, m] : second.missing) EXPECT_EQ(m.reasons, first.missing.at(f).reasons) << f;
  for (const auto& [f, r] : sent) {
    const RgbImage& truth = scene.seq->frames[f].color;
    std::size_t wrong = 0, changed = 0;
    for (std::size_t p = 0; p < r.alpha.size(); ++p) {
      const bool masked = r.alpha[p] != 0;
      for (int c = 0; c < 3; ++c) {
        const std::size_t i = 3 * p + std::size_t(c);
        wrong += masked && second.frames[f].pixels[i] != truth.pixels[i];
        changed += !masked && second.frames[f].pixels[i] != first.frames[f].pixels[i];
      }
    }
    EXPECT_EQ(wrong, 0u) << "frame " << f << ": sent pixels that do not decode to the render";
    EXPECT_EQ(changed, 0u) << "frame " << f << ": pixels that were not sent changed";
  }
  // By rate and distortion instead: lossless or AV1, never further from the
  // sent pixels than the synthesis was.
  settings.exact_sent_pixels = false;
  const Encoded third = encode(source, settings);
  EXPECT_GT(third.stats.sent_pixel_frames, 0u);
  EXPECT_LE(third.stats.bytes_sent_pixels, second.stats.bytes_sent_pixels);
  for (const auto& [f, r] : sent) {
    double before = 0, after = 0;
    for (std::size_t p = 0; p < r.alpha.size(); ++p)
      for (int c = 0; c < 3 && r.alpha[p]; ++c) {
        const std::size_t i = 3 * p + std::size_t(c);
        const double d0 = double(first.frames[f].pixels[i]) - r.color.pixels[i];
        const double d1 = double(third.frames[f].pixels[i]) - r.color.pixels[i];
        before += d0 * d0, after += d1 * d1;
      }
    EXPECT_LE(after, before) << "frame " << f;
  }
}

}  // namespace
