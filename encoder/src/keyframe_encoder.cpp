#include "mm/encoder/keyframe_encoder.h"

#include <aom/aom_encoder.h>
#include <aom/aomcx.h>
#include <zstd.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "mm/core/keyframe_decoder.h"

namespace mm::enc {
namespace {

void check_image(const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0)
    throw std::invalid_argument("encode_keyframe: empty image (" + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + ")");
  const std::size_t expected = std::size_t(image.width) * std::size_t(image.height) * 3;
  if (image.pixels.size() != expected)
    throw std::invalid_argument("encode_keyframe: " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " image has " +
                                std::to_string(image.pixels.size()) + " bytes of pixels, expected " +
                                std::to_string(expected));
}

std::uint8_t clamp8(int v) {
  return static_cast<std::uint8_t>(std::clamp(v, 0, 255));
}

// ---------------------------------------------------------------- codec 0

std::vector<std::uint8_t> encode_lossless(const RgbImage& image, int level) {
  const std::vector<std::uint8_t> residuals = lossless_residuals(image);
  std::vector<std::uint8_t> payload(ZSTD_compressBound(residuals.size()));
  // ZSTD_compress writes the content size into the frame header (and no
  // dictionary ID); the checksum flag is off by default.
  const std::size_t written =
      ZSTD_compress(payload.data(), payload.size(), residuals.data(), residuals.size(), level);
  if (ZSTD_isError(written))
    throw std::runtime_error(std::string("encode_keyframe: zstd compression failed: ") +
                             ZSTD_getErrorName(written));
  payload.resize(written);
  return payload;
}

// ---------------------------------------------------------------- codec 1

// libaom handles released on every path (members, so also when the
// constructor of Av1Encoder throws half-way).
struct AomCodec {
  aom_codec_ctx_t ctx{};
  bool initialised = false;
  AomCodec() = default;
  AomCodec(const AomCodec&) = delete;
  AomCodec& operator=(const AomCodec&) = delete;
  ~AomCodec() {
    if (initialised) aom_codec_destroy(&ctx);
  }
};

struct AomImage {
  aom_image_t img{};
  bool allocated = false;
  AomImage() = default;
  AomImage(const AomImage&) = delete;
  AomImage& operator=(const AomImage&) = delete;
  ~AomImage() {
    if (allocated) aom_img_free(&img);
  }
};

// The libaom encoder set up for one key frame; every libaom error becomes a
// std::runtime_error naming the call and libaom's detail message.
class Av1Encoder {
 public:
  Av1Encoder(int width, int height, const KeyframeSettings& settings) {
    aom_codec_iface_t* iface = aom_codec_av1_cx();
    if (iface == nullptr) throw std::runtime_error("encode_keyframe: libaom has no AV1 encoder");
    aom_codec_enc_cfg_t cfg;
#ifdef AOM_USAGE_ALL_INTRA
    const unsigned usage = AOM_USAGE_ALL_INTRA;
    const int max_speed = 9;
#else
    const unsigned usage = AOM_USAGE_GOOD_QUALITY;
    const int max_speed = 6;
#endif
    check(aom_codec_enc_config_default(iface, &cfg, usage), "aom_codec_enc_config_default");
    cfg.g_w = unsigned(width);
    cfg.g_h = unsigned(height);
    cfg.g_profile = 1;  // 4:4:4, 8 or 10 bit
    cfg.g_bit_depth = AOM_BITS_8;
    cfg.g_input_bit_depth = 8;
    cfg.g_threads = 1;
    cfg.g_lag_in_frames = 0;
    cfg.g_limit = 1;  // a single frame
    cfg.g_timebase.num = 1;
    cfg.g_timebase.den = 1;
    cfg.rc_end_usage = AOM_Q;
    cfg.rc_min_quantizer = 0;
    cfg.rc_max_quantizer = 63;
    cfg.kf_mode = AOM_KF_AUTO;
    cfg.kf_min_dist = 0;
    cfg.kf_max_dist = 0;  // every frame a key frame (matters for the good-quality fallback)
    check(aom_codec_enc_init(&codec_.ctx, iface, &cfg, 0), "aom_codec_enc_init");
    codec_.initialised = true;

#define MM_AOM_CONTROL(id, value) check(AOM_CODEC_CONTROL_TYPECHECKED(&codec_.ctx, id, value), #id)
    MM_AOM_CONTROL(AOME_SET_CPUUSED, std::clamp(settings.speed, 0, max_speed));
    MM_AOM_CONTROL(AOME_SET_CQ_LEVEL, static_cast<unsigned>(av1_cq_level(settings.quality)));
    MM_AOM_CONTROL(AV1E_SET_COLOR_PRIMARIES, int(AOM_CICP_CP_BT_709));
    MM_AOM_CONTROL(AV1E_SET_TRANSFER_CHARACTERISTICS, int(AOM_CICP_TC_SRGB));
    MM_AOM_CONTROL(AV1E_SET_MATRIX_COEFFICIENTS, int(AOM_CICP_MC_SMPTE_YCGCO));
    MM_AOM_CONTROL(AV1E_SET_COLOR_RANGE, int(AOM_CR_FULL_RANGE));
#undef MM_AOM_CONTROL

    if (aom_img_alloc(&image_.img, AOM_IMG_FMT_I444, unsigned(width), unsigned(height), 1) == nullptr)
      throw std::runtime_error("encode_keyframe: aom_img_alloc failed for a " + std::to_string(width) + "x" +
                               std::to_string(height) + " I444 image");
    image_.allocated = true;
    image_.img.cp = AOM_CICP_CP_BT_709;
    image_.img.tc = AOM_CICP_TC_SRGB;
    image_.img.mc = AOM_CICP_MC_SMPTE_YCGCO;
    image_.img.range = AOM_CR_FULL_RANGE;
    image_.img.monochrome = 0;
  }

  aom_image_t& image() {
    return image_.img;
  }

  // Encodes the image as one key frame, flushes, and returns all packets'
  // bytes concatenated: one temporal unit of the Low Overhead Bitstream Format.
  std::vector<std::uint8_t> encode() {
    std::vector<std::uint8_t> out;
    check(aom_codec_encode(&codec_.ctx, &image_.img, 0, 1, AOM_EFLAG_FORCE_KF), "aom_codec_encode");
    collect(out);
    for (int round = 0; round < 64; ++round) {  // flush until no more packets
      check(aom_codec_encode(&codec_.ctx, nullptr, 0, 0, 0), "aom_codec_encode (flush)");
      if (!collect(out)) break;
    }
    if (out.empty()) throw std::runtime_error("encode_keyframe: libaom produced no data");
    return out;
  }

 private:
  bool collect(std::vector<std::uint8_t>& out) {
    bool any = false;
    aom_codec_iter_t iter = nullptr;
    while (const aom_codec_cx_pkt_t* packet = aom_codec_get_cx_data(&codec_.ctx, &iter)) {
      if (packet->kind != AOM_CODEC_CX_FRAME_PKT) continue;
      const auto* bytes = static_cast<const std::uint8_t*>(packet->data.frame.buf);
      out.insert(out.end(), bytes, bytes + packet->data.frame.sz);
      any = true;
    }
    return any;
  }

  void check(aom_codec_err_t err, const char* what) {
    if (err == AOM_CODEC_OK) return;
    std::string message =
        std::string("encode_keyframe: libaom ") + what + " failed: " + aom_codec_err_to_string(err);
    const char* detail = codec_.initialised ? aom_codec_error_detail(&codec_.ctx) : nullptr;
    if (detail != nullptr && *detail != 0) message += std::string(" (") + detail + ")";
    throw std::runtime_error(message);
  }

  AomCodec codec_;
  AomImage image_;
};

std::vector<std::uint8_t> encode_av1(const RgbImage& image, const KeyframeSettings& settings) {
  Av1Encoder encoder(image.width, image.height, settings);
  std::vector<std::uint8_t> planes;
  rgb_to_ycgco(image, planes);
  aom_image_t& img = encoder.image();
  const std::size_t w = std::size_t(image.width), h = std::size_t(image.height);
  for (std::size_t k = 0; k < 3; ++k)
    for (std::size_t j = 0; j < h; ++j)
      std::copy_n(planes.data() + (k * h + j) * w, w, img.planes[k] + std::ptrdiff_t(j) * img.stride[k]);
  return encoder.encode();
}

}  // namespace

int av1_cq_level(int quality) {
  const int q = std::clamp(quality, 0, 100);
  return std::clamp((6300 - 63 * q + 50) / 100, 0, 63);  // round half up; the numerator is >= 0
}

void rgb_to_ycgco(const RgbImage& image, std::vector<std::uint8_t>& ycgco) {
  const std::size_t n = std::size_t(image.width) * std::size_t(image.height);
  ycgco.resize(3 * n);
  std::uint8_t *y = ycgco.data(), *cg = y + n, *co = cg + n;
  const std::uint8_t* src = image.pixels.data();
  for (std::size_t p = 0; p < n; ++p) {
    const int r = src[3 * p], g = src[3 * p + 1], b = src[3 * p + 2];
    // floor(x / 4 + 0.5) = (x + 2) >> 2 and floor(x / 2 + 0.5) = (x + 1) >> 1,
    // arithmetic shifts (C++20) for negative x.
    y[p] = clamp8((r + 2 * g + b + 2) >> 2);
    cg[p] = clamp8(((2 * g - r - b + 2) >> 2) + 128);
    co[p] = clamp8(((r - b + 1) >> 1) + 128);
  }
}

std::vector<std::uint8_t> lossless_residuals(const RgbImage& image) {
  check_image(image);
  const std::size_t w = std::size_t(image.width), h = std::size_t(image.height), n = w * h;
  std::vector<std::uint8_t> planes(3 * n), residuals(3 * n);
  const std::uint8_t* src = image.pixels.data();
  for (std::size_t p = 0; p < n; ++p) {
    const std::uint8_t r = src[3 * p], g = src[3 * p + 1], b = src[3 * p + 2];
    planes[p] = g;
    planes[n + p] = static_cast<std::uint8_t>(r - g);
    planes[2 * n + p] = static_cast<std::uint8_t>(b - g);
  }
  for (std::size_t k = 0; k < 3; ++k) {
    const std::uint8_t* plane = planes.data() + k * n;
    std::uint8_t* res = residuals.data() + k * n;
    for (std::size_t j = 0; j < h; ++j)
      for (std::size_t i = 0; i < w; ++i)
        res[j * w + i] = static_cast<std::uint8_t>(plane[j * w + i] - core::med_predict(plane, w, i, j));
  }
  return residuals;
}

EncodedKeyframe encode_keyframe(const RgbImage& image, const KeyframeSettings& settings) {
  check_image(image);
  EncodedKeyframe out;
  if (settings.lossless) {
    out.codec = core::kKeyframeLossless;
    out.payload = encode_lossless(image, settings.zstd_level);
  } else {
    out.codec = core::kKeyframeAv1;
    out.payload = encode_av1(image, settings);
  }
  return out;
}

}  // namespace mm::enc
