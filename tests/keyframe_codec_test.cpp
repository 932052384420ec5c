// The keyframe codecs: lossless round trips, the MED predictor and colour
// transform on a 3x2 image worked out by hand, AV1 quality and determinism,
// the AV1 constraints the decoder enforces (streams libaom can make but the
// spec forbids), and corrupt inputs of every kind, which must fail cleanly.
#include <aom/aom_encoder.h>
#include <aom/aomcx.h>
#include <dav1d/dav1d.h>
#include <gtest/gtest.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mm/core/keyframe_decoder.h"
#include "mm/encoder/keyframe_encoder.h"

namespace {

using mm::RgbImage;
using mm::core::decode_keyframe;
using mm::core::kKeyframeAv1;
using mm::core::kKeyframeLossless;
using mm::enc::encode_keyframe;
using mm::enc::EncodedKeyframe;
using mm::enc::KeyframeSettings;

std::uint8_t clamp8(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

// Gradients, a checkerboard of extremes (to wrap the mod-256 colour
// transform) and strong noise: every predictor case and residual value occurs.
RgbImage detailed_image(int w, int h, unsigned seed) {
  RgbImage img(w, h);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> noise(-40, 40);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = img.at(x, y);
      if ((x / 5 + y / 4) % 4 == 0) {
        p[0] = (x + y) % 2 ? 255 : 0;
        p[1] = (x + y) % 2 ? 0 : 255;
        p[2] = std::uint8_t(rng() & 0xFF);
      } else {
        p[0] = clamp8(7.0 * x + noise(rng));
        p[1] = clamp8(11.0 * y + noise(rng));
        p[2] = clamp8(128 + 3.0 * (x - y) + noise(rng));
      }
    }
  return img;
}

// Gradients, a soft blob, mid-frequency stripes, a hard-edged rectangle and
// mild noise: smooth-ish, like a rendered keyframe.
RgbImage smooth_image(int w, int h) {
  RgbImage img(w, h);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 2.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = double(x) / w, v = double(y) / h;
      const double blob = std::exp(-((u - 0.6) * (u - 0.6) + (v - 0.4) * (v - 0.4)) * 12.0);
      const double stripes = 25 * std::sin(0.5 * x + 0.3 * y);
      const bool box = x > w / 5 && x < w / 2 && y > h / 3 && y < 3 * h / 4;
      std::uint8_t* p = img.at(x, y);
      p[0] = clamp8(40 + 150 * u + 60 * blob + stripes + (box ? 60 : 0) + noise(rng));
      p[1] = clamp8(90 + 80 * v + 50 * std::cos(7 * u + 3 * v) - stripes + noise(rng));
      p[2] = clamp8(200 - 120 * u * v - 70 * blob + (box ? -90 : 0) + noise(rng));
    }
  return img;
}

double psnr(const RgbImage& a, const RgbImage& b) {
  double sse = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const double d = double(a.pixels[i]) - double(b.pixels[i]);
    sse += d * d;
  }
  if (sse == 0) return 1e9;
  return 10.0 * std::log10(255.0 * 255.0 * double(a.pixels.size()) / sse);
}

KeyframeSettings lossy(int quality) {
  KeyframeSettings s;
  s.lossless = false;
  s.quality = quality;
  return s;
}

bool decode(const EncodedKeyframe& k, int w, int h, RgbImage& out, std::string& error, int threads = 1) {
  return decode_keyframe(k.codec, k.payload.data(), k.payload.size(), w, h, out, error, threads);
}

void expect_same(const RgbImage& a, const RgbImage& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  EXPECT_TRUE(a.pixels == b.pixels);
}

// ------------------------------------------------------------------ lossless

TEST(LosslessKeyframe, RoundTripIsBitExactOnDetailedOddSizedImage) {
  const RgbImage img = detailed_image(37, 23, 1);
  const EncodedKeyframe k = encode_keyframe(img, KeyframeSettings{});
  EXPECT_EQ(k.codec, kKeyframeLossless);
  RgbImage out;
  std::string error;
  ASSERT_TRUE(decode(k, 37, 23, out, error)) << error;
  EXPECT_TRUE(error.empty());
  expect_same(out, img);
}

TEST(LosslessKeyframe, RoundTripAtSeveralLevelsAndSizes) {
  for (int level : {1, 3, 19}) {
    for (auto [w, h] : {std::pair{1, 40}, std::pair{40, 1}, std::pair{64, 64}, std::pair{129, 3}}) {
      const RgbImage img = detailed_image(w, h, unsigned(level * 1000 + w));
      KeyframeSettings s;
      s.zstd_level = level;
      const EncodedKeyframe k = encode_keyframe(img, s);
      RgbImage out;
      std::string error;
      ASSERT_TRUE(decode(k, w, h, out, error)) << error;
      expect_same(out, img);
    }
  }
}

TEST(LosslessKeyframe, RoundTripOneByOne) {
  for (auto rgb : {std::array<std::uint8_t, 3>{0, 0, 0}, std::array<std::uint8_t, 3>{255, 0, 255},
                   std::array<std::uint8_t, 3>{1, 254, 3}, std::array<std::uint8_t, 3>{255, 255, 255}}) {
    RgbImage img(1, 1);
    std::copy(rgb.begin(), rgb.end(), img.pixels.begin());
    const EncodedKeyframe k = encode_keyframe(img, KeyframeSettings{});
    RgbImage out;
    std::string error;
    ASSERT_TRUE(decode(k, 1, 1, out, error)) << error;
    expect_same(out, img);
    // The one residual triple is the colour transform itself (prediction 0).
    const std::vector<std::uint8_t> res = mm::enc::lossless_residuals(img);
    EXPECT_EQ(res, (std::vector<std::uint8_t>{rgb[1], std::uint8_t(rgb[0] - rgb[1]),
                                              std::uint8_t(rgb[2] - rgb[1])}));
  }
}

TEST(LosslessKeyframe, PayloadIsOneZstdFrameWithContentSize) {
  const RgbImage img = detailed_image(37, 23, 2);
  const EncodedKeyframe k = encode_keyframe(img, KeyframeSettings{});
  ASSERT_GE(k.payload.size(), 4u);
  EXPECT_EQ(ZSTD_getFrameContentSize(k.payload.data(), k.payload.size()), 37ull * 23 * 3);
  EXPECT_EQ(ZSTD_findFrameCompressedSize(k.payload.data(), k.payload.size()), k.payload.size());
  std::vector<std::uint8_t> content(37 * 23 * 3);
  ASSERT_EQ(ZSTD_decompress(content.data(), content.size(), k.payload.data(), k.payload.size()),
            content.size());
  EXPECT_EQ(content, mm::enc::lossless_residuals(img));
}

// A 3x2 image chosen through its transformed planes g = G, r = R - G,
// b = B - G so that every MED case occurs; the residuals are worked out by
// hand below (a = left, b = above, c = above-left; x' = residual).
//
//   g plane  10  20   5      (0,0) pred 0 -> 10      (1,0) left 10 -> 10
//            15  25   8      (2,0) left 20 -> 5-20 = 241
//                            (0,1) above 10 -> 5
//                            (1,1) a15 b20 c10: c <= min -> max = 20 -> 5
//                            (2,1) a25 b5 c20: between -> 25+5-20 = 10 -> 8-10 = 254
//   r plane 100  90  80      (0,0) 100   (1,0) 90-100 = 246   (2,0) 80-90 = 246
//            50  40 200      (0,1) above 100 -> 50-100 = 206
//                            (1,1) a50 b90 c100: c >= max -> min = 50 -> 40-50 = 246
//                            (2,1) a40 b80 c90: c >= max -> min = 40 -> 160
//   b plane   0 255 128      (0,0) 0   (1,0) 255   (2,0) 128-255 = 129
//           255   0   1      (0,1) above 0 -> 255
//                            (1,1) a255 b255 c0: c <= min -> 255 -> 0-255 = 1
//                            (2,1) a0 b128 c255: c >= max -> 0 -> 1
// RGB: R = r + G, B = b + G (mod 256).
TEST(LosslessKeyframe, MedPredictorAndColourTransformByHand) {
  RgbImage img(3, 2);
  const std::uint8_t rgb[6][3] = {{110, 10, 10}, {110, 20, 19}, {85, 5, 133},  // row 0
                                  {65, 15, 14},  {65, 25, 25},  {208, 8, 9}};  // row 1
  for (int p = 0; p < 6; ++p) std::copy(rgb[p], rgb[p] + 3, img.pixels.begin() + 3 * p);

  const std::vector<std::uint8_t> expected = {10,  10,  241, 5,   5,   254,  // g
                                              100, 246, 246, 206, 246, 160,  // r
                                              0,   255, 129, 255, 1,   1};   // b
  EXPECT_EQ(mm::enc::lossless_residuals(img), expected);

  RgbImage back;
  mm::core::lossless_reconstruct(expected.data(), 3, 2, back);
  expect_same(back, img);

  const EncodedKeyframe k = encode_keyframe(img, KeyframeSettings{});
  RgbImage out;
  std::string error;
  ASSERT_TRUE(decode(k, 3, 2, out, error)) << error;
  expect_same(out, img);
}

TEST(LosslessKeyframe, MedPredictorEdgeRules) {
  // 2x2 plane: first row from the left, first column from above, (0,0) from 0.
  const std::uint8_t plane[4] = {50, 60, 70, 0};
  EXPECT_EQ(mm::core::med_predict(plane, 2, 0, 0), 0);
  EXPECT_EQ(mm::core::med_predict(plane, 2, 1, 0), 50);
  EXPECT_EQ(mm::core::med_predict(plane, 2, 0, 1), 50);
  EXPECT_EQ(mm::core::med_predict(plane, 2, 1, 1), 70);  // a70 b60 c50: c <= min -> max
  const std::uint8_t edge[4] = {60, 60, 60, 0};          // a = b = c: all cases agree
  EXPECT_EQ(mm::core::med_predict(edge, 2, 1, 1), 60);
  const std::uint8_t mid[4] = {100, 200, 0, 0};  // a0 b200 c100: between -> 100
  EXPECT_EQ(mm::core::med_predict(mid, 2, 1, 1), 100);
}

// ---------------------------------------------------------------------- AV1

TEST(Av1Keyframe, QualityAndSize) {
  const int w = 128, h = 80;
  const RgbImage img = smooth_image(w, h);
  const EncodedKeyframe lossless_k = encode_keyframe(img, KeyframeSettings{});
  std::size_t previous = 0;
  for (int q : {10, 40, 70, 90}) {
    const EncodedKeyframe k = encode_keyframe(img, lossy(q));
    EXPECT_EQ(k.codec, kKeyframeAv1);
    RgbImage out;
    std::string error;
    ASSERT_TRUE(decode(k, w, h, out, error)) << "quality " << q << ": " << error;
    const double db = psnr(out, img);
    if (q == 90) {
      EXPECT_GT(db, 35.0);
    }
    if (q == 40) {
      EXPECT_GT(db, 28.0);
    }
    EXPECT_LT(k.payload.size(), lossless_k.payload.size()) << "quality " << q;
    EXPECT_GT(k.payload.size(), previous) << "quality " << q;
    previous = k.payload.size();
    std::printf("quality %d (cq %d): %zu bytes, PSNR %.2f dB (lossless %zu bytes)\n", q,
                mm::enc::av1_cq_level(q), k.payload.size(), db, lossless_k.payload.size());
  }
}

TEST(Av1Keyframe, CqLevelMapping) {
  EXPECT_EQ(mm::enc::av1_cq_level(100), 0);
  EXPECT_EQ(mm::enc::av1_cq_level(90), 6);   // 6.3
  EXPECT_EQ(mm::enc::av1_cq_level(80), 13);  // 12.6
  EXPECT_EQ(mm::enc::av1_cq_level(50), 32);  // 31.5 rounds up
  EXPECT_EQ(mm::enc::av1_cq_level(40), 38);  // 37.8
  EXPECT_EQ(mm::enc::av1_cq_level(0), 63);
  EXPECT_EQ(mm::enc::av1_cq_level(-5), 63);
  EXPECT_EQ(mm::enc::av1_cq_level(300), 0);
}

TEST(Av1Keyframe, YCgCoRoundTripWithoutCompression) {
  // The decoder's integer inverse applied to the encoder's forward transform
  // stays within 1 of the original for every colour of a coarse cube.
  RgbImage img(16, 16 * 16);
  for (int i = 0; i < 16 * 16 * 16; ++i) {
    std::uint8_t* p = &img.pixels[3 * std::size_t(i)];
    p[0] = std::uint8_t((i % 16) * 17);
    p[1] = std::uint8_t((i / 16 % 16) * 17);
    p[2] = std::uint8_t((i / 256) * 17);
  }
  std::vector<std::uint8_t> planes;
  mm::enc::rgb_to_ycgco(img, planes);
  const std::size_t n = img.pixels.size() / 3;
  int worst = 0;
  for (std::size_t p = 0; p < n; ++p) {
    const int y = planes[p], cg = planes[n + p] - 128, co = planes[2 * n + p] - 128;
    const int t = y - cg;
    const int rgb[3] = {std::clamp(t + co, 0, 255), std::clamp(y + cg, 0, 255), std::clamp(t - co, 0, 255)};
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(rgb[c] - img.pixels[3 * p + std::size_t(c)]));
  }
  EXPECT_LE(worst, 1);  // also true over all 2^24 colours
}

TEST(Av1Keyframe, PayloadLayoutAndSignalling) {
  const RgbImage img = smooth_image(37, 23);
  const EncodedKeyframe k = encode_keyframe(img, lossy(80));
  ASSERT_GE(k.payload.size(), 4u);
  EXPECT_EQ(k.payload[0], 0x12);  // OBU_TEMPORAL_DELIMITER, obu_has_size_field
  EXPECT_EQ(k.payload[1], 0x00);  // obu_size 0
  EXPECT_EQ(k.payload[2], 0x0A);  // OBU_SEQUENCE_HEADER, obu_has_size_field
  Dav1dSequenceHeader seq;
  ASSERT_EQ(dav1d_parse_sequence_header(&seq, k.payload.data(), k.payload.size()), 0);
  EXPECT_EQ(seq.profile, 1);
  EXPECT_EQ(seq.layout, DAV1D_PIXEL_LAYOUT_I444);
  EXPECT_EQ(seq.hbd, 0);
  EXPECT_EQ(seq.mtrx, DAV1D_MC_SMPTE_YCGCO);
  EXPECT_EQ(seq.pri, DAV1D_COLOR_PRI_BT709);
  EXPECT_EQ(seq.trc, DAV1D_TRC_SRGB);
  EXPECT_EQ(seq.color_range, 1);
  EXPECT_EQ(seq.film_grain_present, 0);
  EXPECT_EQ(seq.max_width, 37);
  EXPECT_EQ(seq.max_height, 23);

  RgbImage out;
  std::string error;
  ASSERT_TRUE(decode(k, 37, 23, out, error)) << error;
  EXPECT_GT(psnr(out, img), 30.0);
}

TEST(Av1Keyframe, TinyImages) {
  for (auto [w, h] : {std::pair{1, 1}, std::pair{2, 3}, std::pair{17, 1}}) {
    const RgbImage img = smooth_image(w, h);
    const EncodedKeyframe k = encode_keyframe(img, lossy(90));
    RgbImage out;
    std::string error;
    ASSERT_TRUE(decode(k, w, h, out, error)) << w << "x" << h << ": " << error;
    EXPECT_EQ(out.width, w);
    EXPECT_EQ(out.height, h);
  }
}

TEST(Av1Keyframe, DecodingIsDeterministic) {
  const RgbImage img = smooth_image(96, 64);
  const EncodedKeyframe k = encode_keyframe(img, lossy(60));
  RgbImage a, b, c;
  std::string error;
  ASSERT_TRUE(decode(k, 96, 64, a, error)) << error;
  ASSERT_TRUE(decode(k, 96, 64, b, error)) << error;
  ASSERT_TRUE(decode(k, 96, 64, c, error, 4)) << error;
  expect_same(a, b);
  expect_same(a, c);
  // And libaom, single-threaded, is repeatable too.
  EXPECT_EQ(encode_keyframe(img, lossy(60)).payload, k.payload);
}

// Streams libaom can make but the spec forbids: the decoder rejects them.
std::vector<std::uint8_t> aom_encode(int w, int h, aom_img_fmt_t fmt, unsigned profile, int matrix, int range,
                                     int frames = 1) {
  aom_codec_iface_t* iface = aom_codec_av1_cx();
  aom_codec_enc_cfg_t cfg;
  EXPECT_EQ(aom_codec_enc_config_default(iface, &cfg, AOM_USAGE_GOOD_QUALITY), AOM_CODEC_OK);
  cfg.g_w = unsigned(w);
  cfg.g_h = unsigned(h);
  cfg.g_profile = profile;
  cfg.g_lag_in_frames = 0;
  cfg.rc_end_usage = AOM_Q;
  aom_codec_ctx_t ctx;
  EXPECT_EQ(aom_codec_enc_init(&ctx, iface, &cfg, 0), AOM_CODEC_OK);
  AOM_CODEC_CONTROL_TYPECHECKED(&ctx, AOME_SET_CPUUSED, 6);
  AOM_CODEC_CONTROL_TYPECHECKED(&ctx, AOME_SET_CQ_LEVEL, 30u);
  AOM_CODEC_CONTROL_TYPECHECKED(&ctx, AV1E_SET_MATRIX_COEFFICIENTS, matrix);
  AOM_CODEC_CONTROL_TYPECHECKED(&ctx, AV1E_SET_COLOR_RANGE, range);
  aom_image_t* img = aom_img_alloc(nullptr, fmt, unsigned(w), unsigned(h), 1);
  const unsigned chroma_h = fmt == AOM_IMG_FMT_I420 ? unsigned(h + 1) / 2 : unsigned(h);
  for (int p = 0; p < 3; ++p)
    std::fill_n(img->planes[p], std::size_t(img->stride[p]) * (p == 0 ? unsigned(h) : chroma_h),
                100 + 20 * p);
  std::vector<std::uint8_t> out;
  auto collect = [&] {
    aom_codec_iter_t iter = nullptr;
    while (const aom_codec_cx_pkt_t* pkt = aom_codec_get_cx_data(&ctx, &iter))
      if (pkt->kind == AOM_CODEC_CX_FRAME_PKT) {
        const auto* b = static_cast<const std::uint8_t*>(pkt->data.frame.buf);
        out.insert(out.end(), b, b + pkt->data.frame.sz);
      }
  };
  for (int f = 0; f < frames; ++f) {
    EXPECT_EQ(aom_codec_encode(&ctx, img, f, 1, 0), AOM_CODEC_OK);
    collect();
  }
  EXPECT_EQ(aom_codec_encode(&ctx, nullptr, 0, 0, 0), AOM_CODEC_OK);
  collect();
  aom_img_free(img);
  aom_codec_destroy(&ctx);
  return out;
}

void expect_rejected(const std::vector<std::uint8_t>& payload, int w, int h, const std::string& needle) {
  RgbImage out;
  std::string error;
  EXPECT_FALSE(decode_keyframe(kKeyframeAv1, payload.data(), payload.size(), w, h, out, error));
  EXPECT_NE(error.find(needle), std::string::npos) << "error: " << error;
}

TEST(Av1Keyframe, RejectsStreamsOutsideTheProfile) {
  // The baseline: the same helper with the allowed signalling is accepted.
  {
    const auto ok = aom_encode(32, 16, AOM_IMG_FMT_I444, 1, AOM_CICP_MC_SMPTE_YCGCO, AOM_CR_FULL_RANGE);
    RgbImage out;
    std::string error;
    EXPECT_TRUE(decode_keyframe(kKeyframeAv1, ok.data(), ok.size(), 32, 16, out, error)) << error;
  }
  expect_rejected(aom_encode(32, 16, AOM_IMG_FMT_I420, 0, AOM_CICP_MC_SMPTE_YCGCO, AOM_CR_FULL_RANGE), 32, 16,
                  "seq_profile is 0");
  expect_rejected(aom_encode(32, 16, AOM_IMG_FMT_I444, 1, AOM_CICP_MC_BT_709, AOM_CR_FULL_RANGE), 32, 16,
                  "matrix_coefficients is 1");
  expect_rejected(aom_encode(32, 16, AOM_IMG_FMT_I444, 1, AOM_CICP_MC_SMPTE_YCGCO, AOM_CR_STUDIO_RANGE), 32,
                  16, "color_range");
  // Two frames: two temporal units, so a second temporal delimiter.
  expect_rejected(aom_encode(32, 16, AOM_IMG_FMT_I444, 1, AOM_CICP_MC_SMPTE_YCGCO, AOM_CR_FULL_RANGE, 2), 32,
                  16, "unexpected OBU");
}

// ------------------------------------------------------------ corrupt input

void expect_failure(std::uint8_t codec, const std::vector<std::uint8_t>& payload, int w, int h,
                    const char* what) {
  RgbImage out(2, 2);
  out.pixels = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  const RgbImage before = out;
  std::string error = "stale";
  EXPECT_FALSE(decode_keyframe(codec, payload.data(), payload.size(), w, h, out, error)) << what;
  EXPECT_FALSE(error.empty()) << what;
  EXPECT_NE(error, "stale") << what;
  expect_same(out, before);  // untouched on failure
}

// Decoding may succeed (zstd without a checksum cannot tell changed literals)
// but must not crash, and a success is a full image, a failure has a message.
void decode_anything(std::uint8_t codec, const std::vector<std::uint8_t>& payload, int w, int h) {
  RgbImage out;
  std::string error;
  if (decode_keyframe(codec, payload.data(), payload.size(), w, h, out, error)) {
    EXPECT_EQ(out.width, w);
    EXPECT_EQ(out.height, h);
    EXPECT_EQ(out.pixels.size(), std::size_t(w) * std::size_t(h) * 3);
  } else {
    EXPECT_FALSE(error.empty());
  }
}

TEST(CorruptKeyframe, EveryTruncationOfALosslessPayload) {
  const RgbImage img = detailed_image(9, 7, 3);
  const EncodedKeyframe k = encode_keyframe(img, KeyframeSettings{});
  for (std::size_t len = 0; len < k.payload.size(); ++len) {
    const std::vector<std::uint8_t> cut(k.payload.begin(), k.payload.begin() + std::ptrdiff_t(len));
    expect_failure(kKeyframeLossless, cut, 9, 7, ("length " + std::to_string(len)).c_str());
  }
  // A null pointer with size 0 is an empty payload, not a crash.
  RgbImage out;
  std::string error;
  EXPECT_FALSE(decode_keyframe(kKeyframeLossless, nullptr, 0, 9, 7, out, error));
  EXPECT_FALSE(decode_keyframe(kKeyframeAv1, nullptr, 0, 9, 7, out, error));
}

TEST(CorruptKeyframe, SampledTruncationsOfAnAv1Payload) {
  const EncodedKeyframe k = encode_keyframe(smooth_image(40, 24), lossy(70));
  const std::size_t n = k.payload.size();
  for (std::size_t len = 0; len < n; len += (len < 40 ? 1 : 7)) {
    const std::vector<std::uint8_t> cut(k.payload.begin(), k.payload.begin() + std::ptrdiff_t(len));
    expect_failure(kKeyframeAv1, cut, 40, 24, ("length " + std::to_string(len)).c_str());
  }
  const std::vector<std::uint8_t> cut(k.payload.begin(), k.payload.end() - 1);
  expect_failure(kKeyframeAv1, cut, 40, 24, "last byte missing");
}

TEST(CorruptKeyframe, FlippedBytes) {
  const EncodedKeyframe lossless_k = encode_keyframe(detailed_image(9, 7, 4), KeyframeSettings{});
  for (std::size_t i = 0; i < lossless_k.payload.size(); ++i)
    for (int mask : {0x01, 0x10, 0x80, 0xFF}) {
      std::vector<std::uint8_t> bad = lossless_k.payload;
      bad[i] = std::uint8_t(bad[i] ^ mask);
      decode_anything(kKeyframeLossless, bad, 9, 7);
    }
  const EncodedKeyframe av1_k = encode_keyframe(smooth_image(40, 24), lossy(70));
  for (std::size_t i = 0; i < av1_k.payload.size(); i += (i < 64 ? 1 : 5))
    for (int mask : {0x01, 0x20, 0xFF}) {
      std::vector<std::uint8_t> bad = av1_k.payload;
      bad[i] = std::uint8_t(bad[i] ^ mask);
      decode_anything(kKeyframeAv1, bad, 40, 24);
    }
}

TEST(CorruptKeyframe, RandomBytes) {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::uint8_t> junk(rng() % 200);
    for (auto& b : junk) b = std::uint8_t(rng());
    if (trial % 3 == 0 && junk.size() >= 4) {  // zstd magic in front, to get past the first check
      junk[0] = 0x28, junk[1] = 0xB5, junk[2] = 0x2F, junk[3] = 0xFD;
    }
    if (trial % 3 == 1 && junk.size() >= 3) {  // a valid temporal delimiter and a sequence header type
      junk[0] = 0x12, junk[1] = 0x00, junk[2] = 0x0A;
    }
    decode_anything(kKeyframeLossless, junk, 9, 7);
    decode_anything(kKeyframeAv1, junk, 9, 7);
  }
}

TEST(CorruptKeyframe, WrongExpectedSize) {
  const EncodedKeyframe lossless_k = encode_keyframe(detailed_image(9, 7, 5), KeyframeSettings{});
  expect_failure(kKeyframeLossless, lossless_k.payload, 10, 7, "lossless 10x7");
  RgbImage out;
  std::string error;
  EXPECT_FALSE(decode(lossless_k, 9, 8, out, error));
  EXPECT_EQ(error, "lossless keyframe: zstd frame declares 189 bytes, expected 216 (9x8 x 3)");

  const EncodedKeyframe av1_k = encode_keyframe(smooth_image(40, 24), lossy(70));
  expect_failure(kKeyframeAv1, av1_k.payload, 24, 40, "AV1 24x40");
  expect_failure(kKeyframeAv1, av1_k.payload, 40, 25, "AV1 40x25");
  expect_failure(kKeyframeAv1, av1_k.payload, 20, 12, "AV1 20x12 (smaller than the frame)");
  for (auto [w, h] : {std::pair{0, 24}, std::pair{40, 0}, std::pair{-1, 24}, std::pair{40, -5}}) {
    expect_failure(kKeyframeLossless, lossless_k.payload, w, h, "non-positive size");
    expect_failure(kKeyframeAv1, av1_k.payload, w, h, "non-positive size");
  }
  expect_failure(kKeyframeAv1, av1_k.payload, 70000, 24, "beyond AV1 limits");
}

TEST(CorruptKeyframe, UnknownCodecAndSwappedCodecs) {
  const EncodedKeyframe lossless_k = encode_keyframe(detailed_image(9, 7, 6), KeyframeSettings{});
  const EncodedKeyframe av1_k = encode_keyframe(smooth_image(9, 7), lossy(70));
  for (int c : {2, 3, 127, 255}) {
    const auto codec = std::uint8_t(c);
    expect_failure(codec, lossless_k.payload, 9, 7, "unknown codec");
    RgbImage out;
    std::string error;
    decode_keyframe(codec, nullptr, 0, 9, 7, out, error);
    EXPECT_NE(error.find("unknown codec " + std::to_string(codec)), std::string::npos) << error;
  }
  expect_failure(kKeyframeAv1, lossless_k.payload, 9, 7, "lossless payload as AV1");
  expect_failure(kKeyframeLossless, av1_k.payload, 9, 7, "AV1 payload as lossless");
}

TEST(CorruptKeyframe, TrailingAndConcatenatedData) {
  const EncodedKeyframe lossless_k = encode_keyframe(detailed_image(9, 7, 7), KeyframeSettings{});
  std::vector<std::uint8_t> twice = lossless_k.payload;
  twice.insert(twice.end(), lossless_k.payload.begin(), lossless_k.payload.end());
  expect_failure(kKeyframeLossless, twice, 9, 7, "two zstd frames");
  std::vector<std::uint8_t> trailing = lossless_k.payload;
  trailing.push_back(0);
  expect_failure(kKeyframeLossless, trailing, 9, 7, "trailing byte after the zstd frame");

  const EncodedKeyframe av1_k = encode_keyframe(smooth_image(9, 7), lossy(70));
  for (int extra : {0x00, 0x12, 0x7A /* padding OBU with size field */}) {
    std::vector<std::uint8_t> bad = av1_k.payload;
    bad.push_back(std::uint8_t(extra));
    bad.push_back(0x00);
    expect_failure(kKeyframeAv1, bad, 9, 7, "trailing bytes after the AV1 frame");
  }
  std::vector<std::uint8_t> av1_twice = av1_k.payload;
  av1_twice.insert(av1_twice.end(), av1_k.payload.begin(), av1_k.payload.end());
  expect_failure(kKeyframeAv1, av1_twice, 9, 7, "two AV1 temporal units");
  // Without the temporal delimiter.
  expect_failure(kKeyframeAv1, std::vector<std::uint8_t>(av1_k.payload.begin() + 2, av1_k.payload.end()), 9,
                 7, "no temporal delimiter");
}

TEST(CorruptKeyframe, ZstdFrameWithoutContentSize) {
  const RgbImage img = detailed_image(9, 7, 8);
  const std::vector<std::uint8_t> residuals = mm::enc::lossless_residuals(img);
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  ASSERT_NE(cctx, nullptr);
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_contentSizeFlag, 0);
  std::vector<std::uint8_t> payload(ZSTD_compressBound(residuals.size()));
  ZSTD_outBuffer output{payload.data(), payload.size(), 0};
  ZSTD_inBuffer input{residuals.data(), residuals.size(), 0};
  // Streaming without a pledged size leaves the content size out.
  const std::size_t left = ZSTD_compressStream2(cctx, &output, &input, ZSTD_e_end);
  ZSTD_freeCCtx(cctx);
  ASSERT_EQ(left, 0u);
  payload.resize(output.pos);
  ASSERT_EQ(ZSTD_getFrameContentSize(payload.data(), payload.size()), ZSTD_CONTENTSIZE_UNKNOWN);
  RgbImage out;
  std::string error;
  EXPECT_FALSE(decode_keyframe(kKeyframeLossless, payload.data(), payload.size(), 9, 7, out, error));
  EXPECT_NE(error.find("does not declare its content size"), std::string::npos) << error;
}

TEST(KeyframeEncoder, RejectsBadImages) {
  RgbImage empty;
  EXPECT_THROW(encode_keyframe(empty, KeyframeSettings{}), std::invalid_argument);
  RgbImage wrong(4, 4);
  wrong.pixels.pop_back();
  EXPECT_THROW(encode_keyframe(wrong, KeyframeSettings{}), std::invalid_argument);
  EXPECT_THROW(encode_keyframe(wrong, lossy(50)), std::invalid_argument);
}

}  // namespace
