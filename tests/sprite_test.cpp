// Image-based primitives (paper 4.4): an object rendered alone with alpha (a
// "sprite"), encoded with its alpha, decoded at the views between keyframes
// and composited over a background, against the renderer's own composite of
// the object over the same background at those views. Alpha is the decoder's
// coverage: 255 where a block of the object arrived, 0 elsewhere (no fill).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "mm/analysis/metrics.h"
#include "mm/encoder/sequence_encoder.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"
#include "mmdec/mmdec.h"

namespace {

constexpr int kWidth = 192, kHeight = 108, kFrames = 25;

struct Sprite {
  std::vector<mm::scene::RenderedFrame> frames;
  std::vector<mm::Camera> cameras;
};

Sprite render_sprite(mm::scene::PathKind path) {
  Sprite s;
  mm::scene::RenderSettings rs;
  rs.width = kWidth;
  rs.height = kHeight;
  rs.sprite = true;
  for (const auto& p : mm::scene::make_camera_path(path, kFrames)) {
    mm::Camera c;
    c.k = mm::scene::default_intrinsics(kWidth, kHeight);
    c.cam_to_world = p.cam_to_world;
    s.cameras.push_back(c);
    s.frames.push_back(mm::scene::render_museum(c, rs));
  }
  return s;
}

// What an encoder reads of a sprite (as mmenc --alpha makes it of RGBA
// images): depth kTransparentDepth and colour 0 where alpha is 0.
mm::enc::FrameSource source_of(const Sprite& s) {
  mm::enc::FrameSource src;
  src.frame_count = s.frames.size();
  src.width = kWidth;
  src.height = kHeight;
  src.camera = [&s](std::size_t i) { return s.cameras[i]; };
  src.load = [&s](std::size_t i, mm::RgbImage& c, mm::DepthImage& d) {
    c = s.frames[i].color;
    d = s.frames[i].depth;
    for (std::size_t p = 0; p < s.frames[i].alpha.size(); ++p)
      if (s.frames[i].alpha[p] == 0) d.values[p] = mm::kTransparentDepth;
  };
  return src;
}

// A background with detail everywhere, so a wrong alpha shows.
mm::RgbImage background() {
  mm::RgbImage bg(kWidth, kHeight);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      std::uint8_t* p = bg.at(x, y);
      const bool check = ((x / 8) + (y / 8)) % 2 == 0;
      p[0] = std::uint8_t(check ? 40 + x : 200 - y);
      p[1] = std::uint8_t(check ? 180 : 60 + y);
      p[2] = std::uint8_t(check ? 90 : 230 - x / 2);
    }
  return bg;
}

mm::RgbImage composite(const mm::RgbImage& rgb, const std::vector<std::uint8_t>& alpha,
                       const mm::RgbImage& bg) {
  mm::RgbImage out = bg;
  for (std::size_t i = 0; i < alpha.size(); ++i)
    if (alpha[i])
      for (int c = 0; c < 3; ++c) out.pixels[3 * i + std::size_t(c)] = rgb.pixels[3 * i + std::size_t(c)];
  return out;
}

struct Decoded {
  mm::RgbImage rgb;
  std::vector<std::uint8_t> alpha;
};

Decoded split_rgba(const MmdecPicture& p) {
  Decoded d{mm::RgbImage(int(p.width), int(p.height)), {}};
  d.alpha.resize(std::size_t(p.width) * p.height);
  for (std::uint32_t y = 0; y < p.height; ++y)
    for (std::uint32_t x = 0; x < p.width; ++x) {
      const std::uint8_t* px = p.data + std::ptrdiff_t(y) * p.stride + 4 * x;
      std::copy_n(px, 3, d.rgb.at(int(x), int(y)));
      d.alpha[std::size_t(y) * p.width + x] = px[3];
    }
  return d;
}

struct Figures {
  double psnr_inbetweens = 0;  // the composites of the in-betweens, summed error
  double worst_frame_psnr = 1e9;
  double alpha_agreement = 1;  // fraction of pixels whose alpha equals the render's, worst frame
  double alpha_iou = 1;        // object pixels: |decoded and rendered| / |decoded or rendered|, worst frame
  std::size_t bytes = 0;
  // Over the in-betweens: pixels of alpha 255 outside the rendered object
  // (the union of both keyframes' silhouettes), of alpha 0 inside it (cracks,
  // what neither keyframe saw), and the object's pixels.
  std::size_t extra = 0, missing = 0, object = 0;
};

Figures run(mm::scene::PathKind path, bool lossless, std::vector<std::uint8_t>* stream_out = nullptr) {
  const Sprite s = render_sprite(path);
  mm::enc::SequenceSettings settings;
  settings.keyint = 8;
  settings.alpha = true;
  settings.keyframe.lossless = lossless;
  mm::enc::SequenceStats stats;
  const std::vector<std::uint8_t> bytes = mm::enc::encode_sequence(source_of(s), settings, stats);
  if (stream_out) *stream_out = bytes;
  Figures f;
  f.bytes = bytes.size();
  MmdecSettings ds;
  mmdec_default_settings(&ds);
  ds.output_alpha = 1;
  MmdecContext* c = nullptr;
  EXPECT_EQ(mmdec_open(&c, bytes.data(), bytes.size(), &ds), 0) << (c ? mmdec_last_error(c) : "");
  MmdecStreamInfo info;
  EXPECT_EQ(mmdec_get_info(c, &info), 0);
  EXPECT_EQ(info.has_alpha, 1u);
  // Node geometry and coded frame params make it 2.1, which includes 1.2's
  // alpha.
  EXPECT_EQ(info.version_major, 2u);
  EXPECT_EQ(info.version_minor, 1u);
  const mm::RgbImage bg = background();
  mm::analysis::PsnrAccumulator between;
  for (std::uint32_t i = 0; i < info.frame_count; ++i) {
    MmdecFrameInfo fi;
    EXPECT_EQ(mmdec_get_frame_info(c, i, &fi), 0);
    MmdecPicture p;
    EXPECT_EQ(mmdec_decode_frame(c, i, &p), 0) << mmdec_last_error(c);
    EXPECT_EQ(p.format, MMDEC_PIXEL_RGBA32);
    EXPECT_EQ(p.stride, 4 * kWidth);
    const Decoded d = split_rgba(p);
    mmdec_picture_unref(&p);
    const mm::scene::RenderedFrame& truth = s.frames[i];
    std::size_t agree = 0, both = 0, either = 0;
    for (std::size_t k = 0; k < d.alpha.size(); ++k) {
      EXPECT_TRUE(d.alpha[k] == 0 || d.alpha[k] == 255);
      if (d.alpha[k] == 0) {
        EXPECT_EQ(d.rgb.pixels[3 * k] | d.rgb.pixels[3 * k + 1] | d.rgb.pixels[3 * k + 2], 0);
      }
      agree += d.alpha[k] == truth.alpha[k];
      if (fi.kind == MMDEC_FRAME_FACE) {
        f.extra += d.alpha[k] && !truth.alpha[k];
        f.missing += !d.alpha[k] && truth.alpha[k];
        f.object += truth.alpha[k] != 0;
      }
      both += d.alpha[k] && truth.alpha[k];
      either += d.alpha[k] || truth.alpha[k];
    }
    if (fi.kind == MMDEC_FRAME_NODE) {
      // A keyframe's alpha is its mask, exactly.
      EXPECT_EQ(agree, d.alpha.size()) << "keyframe " << i;
      continue;
    }
    const mm::analysis::Psnr q =
        mm::analysis::psnr(composite(d.rgb, d.alpha, bg), composite(truth.color, truth.alpha, bg));
    between.add(q);
    f.worst_frame_psnr = std::min(f.worst_frame_psnr, q.rgb);
    f.alpha_agreement = std::min(f.alpha_agreement, double(agree) / double(d.alpha.size()));
    f.alpha_iou = std::min(f.alpha_iou, either ? double(both) / double(either) : 1.0);
  }
  f.psnr_inbetweens = between.total().rgb;
  mmdec_close(&c);
  std::printf(
      "sprite %s %s: %zu bytes, in-betweens composited over the background %.2f dB (worst frame %.2f), "
      "alpha agreement >= %.4f, object IoU >= %.4f; alpha 255 outside the object %.2f%%, 0 inside it "
      "%.2f%% of its pixels\n",
      mm::scene::path_kind_name(path), lossless ? "lossless" : "AV1", f.bytes, f.psnr_inbetweens,
      f.worst_frame_psnr, f.alpha_agreement, f.alpha_iou, 100.0 * double(f.extra) / double(f.object),
      100.0 * double(f.missing) / double(f.object));
  return f;
}

TEST(Sprite, OrbitCompositesMatchTheRenderersComposite) {
  const Figures f = run(mm::scene::PathKind::orbit, true);
  EXPECT_GE(f.psnr_inbetweens, 30.0);
  EXPECT_GE(f.alpha_agreement, 0.995);
  EXPECT_GE(f.alpha_iou, 0.93);
}

TEST(Sprite, SlideWithAv1KeyframesCompositesMatchTheRenderersComposite) {
  const Figures f = run(mm::scene::PathKind::slide, false);
  EXPECT_GE(f.psnr_inbetweens, 30.0);
  EXPECT_GE(f.alpha_agreement, 0.995);
  EXPECT_GE(f.alpha_iou, 0.93);
}

TEST(Sprite, WithoutOutputAlphaPicturesAreTheSpriteOverBlack) {
  std::vector<std::uint8_t> bytes;
  run(mm::scene::PathKind::orbit, true, &bytes);
  MmdecSettings ds;
  mmdec_default_settings(&ds);
  MmdecContext *rgb = nullptr, *rgba = nullptr;
  ASSERT_EQ(mmdec_open(&rgb, bytes.data(), bytes.size(), &ds), 0);
  ds.output_alpha = 1;
  ASSERT_EQ(mmdec_open(&rgba, bytes.data(), bytes.size(), &ds), 0);
  for (std::uint32_t i : {0u, 3u, 8u}) {
    MmdecPicture a, b;
    ASSERT_EQ(mmdec_decode_frame(rgb, i, &a), 0);
    ASSERT_EQ(mmdec_decode_frame(rgba, i, &b), 0);
    EXPECT_EQ(a.format, MMDEC_PIXEL_RGB24);
    for (std::size_t k = 0; k < std::size_t(kWidth) * kHeight; ++k)
      for (int ch = 0; ch < 3; ++ch)
        ASSERT_EQ(a.data[3 * k + std::size_t(ch)], b.data[4 * k + std::size_t(ch)]);
    mmdec_picture_unref(&a);
    mmdec_picture_unref(&b);
  }
  mmdec_close(&rgb);
  mmdec_close(&rgba);
}

// The caller's buffers: rows of exactly 4 * width bytes written, the
// padding of a wider stride left alone; the same pixels as the library's.
TEST(Sprite, AllocatorGetsRgbaRowsOfFourBytesAPixel) {
  std::vector<std::uint8_t> bytes;
  run(mm::scene::PathKind::slide, false, &bytes);
  struct Buffers {
    static int alloc(MmdecPicture* p, void*) {
      p->stride = std::ptrdiff_t((4 * p->width + 63) / 64 * 64 + 64);
      p->data = static_cast<std::uint8_t*>(std::aligned_alloc(64, std::size_t(p->stride) * p->height));
      std::memset(p->data, 0xAB, std::size_t(p->stride) * p->height);
      return 0;
    }
    static void release(MmdecPicture* p, void*) { std::free(p->data); }
  };
  MmdecSettings ds;
  mmdec_default_settings(&ds);
  ds.output_alpha = 1;
  MmdecContext* own = nullptr;
  ASSERT_EQ(mmdec_open(&own, bytes.data(), bytes.size(), &ds), 0);
  ds.allocator.alloc_picture = Buffers::alloc;
  ds.allocator.release_picture = Buffers::release;
  MmdecContext* theirs = nullptr;
  ASSERT_EQ(mmdec_open(&theirs, bytes.data(), bytes.size(), &ds), 0);
  for (std::uint32_t i : {0u, 5u}) {
    MmdecPicture a, b;
    ASSERT_EQ(mmdec_decode_frame(own, i, &a), 0);
    ASSERT_EQ(mmdec_decode_frame(theirs, i, &b), 0);
    ASSERT_EQ(b.format, MMDEC_PIXEL_RGBA32);
    for (std::uint32_t y = 0; y < b.height; ++y) {
      const std::uint8_t* row = b.data + std::ptrdiff_t(y) * b.stride;
      EXPECT_EQ(std::memcmp(row, a.data + std::ptrdiff_t(y) * a.stride, 4 * std::size_t(b.width)), 0);
      EXPECT_EQ(row[4 * b.width], 0xAB) << "row " << y << ": the padding was written";
    }
    mmdec_picture_unref(&a);
    mmdec_picture_unref(&b);
  }
  mmdec_close(&own);
  mmdec_close(&theirs);
}

TEST(Sprite, StreamsWithoutAlphaStayVersionOneZero) {
  Sprite s = render_sprite(mm::scene::PathKind::orbit);
  mm::enc::SequenceSettings settings;
  settings.keyint = 8;
  settings.planar_geometry = false;  // version 1.x tools only
  mm::enc::SequenceStats stats;
  mm::enc::FrameSource src = source_of(s);
  src.load = [&s](std::size_t i, mm::RgbImage& c, mm::DepthImage& d) {
    c = s.frames[i].color;
    d = s.frames[i].depth;  // the object in front of a sky: no alpha
  };
  const std::vector<std::uint8_t> bytes = mm::enc::encode_sequence(src, settings, stats);
  ASSERT_GT(bytes.size(), 12u);
  EXPECT_EQ(bytes[8], 1);
  EXPECT_EQ(bytes[9], 0);
  MmdecSettings ds;
  mmdec_default_settings(&ds);
  ds.output_alpha = 1;
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open(&c, bytes.data(), bytes.size(), &ds), 0);
  MmdecStreamInfo info;
  ASSERT_EQ(mmdec_get_info(c, &info), 0);
  EXPECT_EQ(info.has_alpha, 0u);
  MmdecPicture p;
  ASSERT_EQ(mmdec_decode_frame(c, 3, &p), 0);
  EXPECT_EQ(p.format, MMDEC_PIXEL_RGB24);  // output_alpha changes nothing without alpha
  mmdec_picture_unref(&p);
  mmdec_close(&c);
}

}  // namespace
