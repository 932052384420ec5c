// What a keyframe costs when it is coded against its synthesised prediction
// instead of intra (issue 17's choice of route, measured before it is built).
//
// For each mmscene path: keyframes at frames 0, S and 2S (S = --spacing).
// Node 0 is coded with libaom at each quality; the prediction of node S is
// node 0 as decoded, warped to S's camera by its planar geometry (a face
// whose sources are both node 0), holes filled: what a decoder holding node
// 0 can make. Node S is then coded three ways at the same cq-level:
//   intra     the codec's keyframe today (AV1 all-intra);
//   ref       an AV1 inter frame whose references libaom's AV1_SET_REFERENCE
//             replaced by the prediction, decoded by libaom with the same
//             reference set; the same with a black reference as a control,
//             which says when the encoder ignored the control;
//   residual  the prediction's error (truth - prediction + 128, clamped) as an
//             AV1 intra picture, added back: the simplest residual coder.
// It prints bytes and RGB PSNR per point and the BD-rate of ref and residual
// against intra. Needs libaom with an encoder and a decoder.
#include <aom/aom_decoder.h>
#include <aom/aom_encoder.h>
#include <aom/aomcx.h>
#include <aom/aomdx.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "bd_rate.h"
#include "mm/analysis/metrics.h"
#include "mm/core/frame_params.h"
#include "mm/core/keyframe_decoder.h"
#include "mm/core/synthesize.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"
#include "node_geometry_encoder.h"

namespace {

using mm::RgbImage;

void check(aom_codec_err_t err, aom_codec_ctx_t* ctx, const char* what) {
  if (err == AOM_CODEC_OK) return;
  const char* detail = ctx ? aom_codec_error_detail(ctx) : nullptr;
  throw std::runtime_error(std::string(what) + ": " + aom_codec_err_to_string(err) +
                           (detail ? std::string(" (") + detail + ")" : ""));
}

void to_image(const RgbImage& rgb, aom_image_t& img) {
  std::vector<std::uint8_t> planes;
  mm::enc::rgb_to_ycgco(rgb, planes);
  const std::size_t n = std::size_t(rgb.width) * std::size_t(rgb.height);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < rgb.height; ++j)
      std::copy_n(planes.data() + std::size_t(k) * n + std::size_t(j) * std::size_t(rgb.width), rgb.width,
                  img.planes[k] + std::ptrdiff_t(j) * img.stride[k]);
}

std::uint8_t clamp8(int v) {
  return std::uint8_t(std::clamp(v, 0, 255));
}

RgbImage from_image(const aom_image_t& img, int w, int h) {
  RgbImage out(w, h);
  std::uint8_t* dst = out.pixels.data();
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const int y = img.planes[0][j * img.stride[0] + i], cg = img.planes[1][j * img.stride[1] + i] - 128,
                co = img.planes[2][j * img.stride[2] + i] - 128, t = y - cg;
      *dst++ = clamp8(t + co);
      *dst++ = clamp8(y + cg);
      *dst++ = clamp8(t - co);
    }
  return out;
}

// Node 0 as a key frame, then node S as an inter frame against `reference`.
struct InterResult {
  std::size_t key_bytes = 0, inter_bytes = 0;
  RgbImage key, inter;  // as libaom's decoder reads them
};

InterResult code_with_reference(const RgbImage& key, const RgbImage& target, const RgbImage& reference,
                                int cq, int speed) {
  const int w = key.width, h = key.height;
  aom_codec_iface_t* cx = aom_codec_av1_cx();
  aom_codec_enc_cfg_t cfg;
  check(aom_codec_enc_config_default(cx, &cfg, AOM_USAGE_GOOD_QUALITY), nullptr, "config");
  cfg.g_w = unsigned(w);
  cfg.g_h = unsigned(h);
  cfg.g_profile = 1;
  cfg.g_threads = 1;
  cfg.g_lag_in_frames = 0;
  cfg.g_timebase = {1, 30};
  cfg.rc_end_usage = AOM_Q;
  cfg.kf_mode = AOM_KF_DISABLED;
  aom_codec_ctx_t enc;
  check(aom_codec_enc_init(&enc, cx, &cfg, 0), nullptr, "enc_init");
  check(aom_codec_control(&enc, AOME_SET_CPUUSED, speed), &enc, "cpu-used");
  check(aom_codec_control(&enc, AOME_SET_CQ_LEVEL, cq), &enc, "cq-level");
  check(aom_codec_control(&enc, AV1E_SET_MATRIX_COEFFICIENTS, int(AOM_CICP_MC_SMPTE_YCGCO)), &enc, "mc");
  check(aom_codec_control(&enc, AV1E_SET_COLOR_RANGE, int(AOM_CR_FULL_RANGE)), &enc, "range");
  aom_image_t img, ref_img;
  aom_img_alloc(&img, AOM_IMG_FMT_I444, unsigned(w), unsigned(h), 1);
  aom_img_alloc(&ref_img, AOM_IMG_FMT_I444, unsigned(w), unsigned(h), 1);
  std::vector<std::vector<std::uint8_t>> packets;
  const auto take = [&] {
    aom_codec_iter_t it = nullptr;
    std::vector<std::uint8_t> tu;
    while (const aom_codec_cx_pkt_t* p = aom_codec_get_cx_data(&enc, &it))
      if (p->kind == AOM_CODEC_CX_FRAME_PKT) {
        const auto* b = static_cast<const std::uint8_t*>(p->data.frame.buf);
        tu.insert(tu.end(), b, b + p->data.frame.sz);
      }
    packets.push_back(std::move(tu));
  };
  to_image(key, img);
  check(aom_codec_encode(&enc, &img, 0, 1, AOM_EFLAG_FORCE_KF), &enc, "encode key");
  take();
  to_image(reference, ref_img);
  // Every reference slot: after a key frame they all hold it, and the
  // encoder may search any of them.
  av1_ref_frame_t ref{};
  ref.img = ref_img;
  for (ref.idx = 0; ref.idx < 7; ++ref.idx)
    check(aom_codec_control(&enc, AV1_SET_REFERENCE, &ref), &enc, "AV1_SET_REFERENCE (encoder)");
  to_image(target, img);
  check(aom_codec_encode(&enc, &img, 1, 1, 0), &enc, "encode inter");
  take();
  aom_codec_destroy(&enc);

  InterResult r;
  r.key_bytes = packets[0].size();
  r.inter_bytes = packets[1].size();
  aom_codec_ctx_t dec;
  check(aom_codec_dec_init(&dec, aom_codec_av1_dx(), nullptr, 0), nullptr, "dec_init");
  for (int k = 0; k < 2; ++k) {
    if (k == 1)
      for (ref.idx = 0; ref.idx < 7; ++ref.idx)
        check(aom_codec_control(&dec, AV1_SET_REFERENCE, &ref), &dec, "AV1_SET_REFERENCE (decoder)");
    check(aom_codec_decode(&dec, packets[std::size_t(k)].data(), packets[std::size_t(k)].size(), nullptr),
          &dec, "decode");
    aom_codec_iter_t it = nullptr;
    const aom_image_t* out = aom_codec_get_frame(&dec, &it);
    if (!out) throw std::runtime_error("libaom decoded no picture");
    (k == 0 ? r.key : r.inter) = from_image(*out, w, h);
  }
  aom_codec_destroy(&dec);
  aom_img_free(&img);
  aom_img_free(&ref_img);
  return r;
}

RgbImage decode_intra(const mm::enc::EncodedKeyframe& k, int w, int h) {
  RgbImage out;
  std::string error;
  if (!mm::core::decode_keyframe(k.codec, k.payload.data(), k.payload.size(), w, h, out, error))
    throw std::runtime_error("keyframe does not decode: " + error);
  return out;
}

// Node 0 (decoded) seen from `target` through its planar geometry.
RgbImage predict(const RgbImage& decoded0, const mm::scene::RenderedFrame& truth0, const mm::Camera& cam0,
                 const mm::Camera& target) {
  mm::enc::NodeGeometrySettings gs;
  gs.unit = mm::enc::geometry_unit({&truth0.depth});
  const mm::enc::SourceView view{&truth0.color, &truth0.depth, cam0};
  mm::enc::NodeGeometryStats stats;
  mm::bs::NodeGeometry g = mm::enc::encode_node_geometry(view, {target}, gs, stats);
  mm::bs::NodeGeometry coded;
  mm::bs::write_geometry(g, std::uint32_t(decoded0.width), std::uint32_t(decoded0.height), &coded);
  mm::bs::Face face;
  face.motion_model = mm::bs::kMotionModelPlanar;
  face.source_count = 2;
  face.max_block_log2 = 0;
  for (auto& row : face.endpoints)
    for (auto& p : row)
      if (!mm::enc::planar_params(cam0, cam0, gs.unit, p)) throw std::runtime_error("endpoint params");
  face.blocks = coded.blocks;
  std::vector<mm::bs::ProjectiveParams> exact(2);
  for (auto& p : exact)
    if (!mm::enc::planar_params(cam0, target, gs.unit, p)) throw std::runtime_error("view params");
  const RgbImage* sources[2] = {&decoded0, &decoded0};
  mm::core::SynthesisScratch scratch;
  mm::core::SynthesisOptions options;
  options.resampling = mm::core::Resampling::bilinear;
  RgbImage out;
  mm::core::synthesize(face, sources, mm::core::face_params(face, 0, &exact), options, scratch, out);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mm_keyframe_prediction_bench: a keyframe coded intra, against its synthesised prediction "
      "(AV1 with the prediction as reference), and as the prediction's AV1-coded error"};
  std::vector<std::string> paths = {"orbit", "walk", "dolly", "pan", "slide"};
  std::string size = "640x360";
  int supersample = 3, spacing = 8, speed = 6;
  std::vector<int> qualities = {40, 55, 70, 85};
  app.add_option("--paths", paths, "mmscene paths")->delimiter(',');
  app.add_option("--size", size, "WxH");
  app.add_option("--supersample", supersample, "mmscene --supersample");
  app.add_option("--spacing", spacing, "frames between keyframes");
  app.add_option("--qualities", qualities, "mmenc --quality values")->delimiter(',');
  app.add_option("--speed", speed, "libaom cpu-used");
  CLI11_PARSE(app, argc, argv);
  int w = 0, h = 0;
  if (std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2) return 2;
  std::printf("path,quality,cq,intra_bytes,intra_db,pred_db,ref_bytes,ref_db,residual_bytes,residual_db\n");
  for (const std::string& name : paths) {
    const auto kind = mm::scene::parse_path_kind(name);
    if (!kind) {
      std::fprintf(stderr, "mm_keyframe_prediction_bench: unknown path %s\n", name.c_str());
      return 2;
    }
    const auto poses = mm::scene::make_camera_path(*kind, 60);
    std::vector<mm::Camera> cams(2);
    std::vector<mm::scene::RenderedFrame> frames;
    for (int k = 0; k < 2; ++k) {
      cams[std::size_t(k)].k = mm::scene::default_intrinsics(w, h);
      cams[std::size_t(k)].cam_to_world = poses[std::size_t(k * spacing)].cam_to_world;
      frames.push_back(mm::scene::render_museum(cams[std::size_t(k)], {w, h, supersample, 0}));
    }
    std::vector<mm::bench::RatePoint> curve[3];
    for (int q : qualities) {
      mm::enc::KeyframeSettings ks;
      ks.lossless = false;
      ks.quality = q;
      ks.speed = speed;
      const RgbImage key = decode_intra(mm::enc::encode_keyframe(frames[0].color, ks), w, h);
      const auto intra = mm::enc::encode_keyframe(frames[1].color, ks);
      const double intra_db = mm::analysis::psnr(decode_intra(intra, w, h), frames[1].color).rgb;
      const RgbImage prediction = predict(key, frames[0], cams[0], cams[1]);
      const double pred_db = mm::analysis::psnr(prediction, frames[1].color).rgb;
      const InterResult ref =
          code_with_reference(frames[0].color, frames[1].color, prediction, mm::enc::av1_cq_level(q), speed);
      const double ref_db = mm::analysis::psnr(ref.inter, frames[1].color).rgb;
      // The control must change what is coded: against a black reference the
      // frame must cost more. libaom 3.6.0's encoder ignores it here (the
      // bytes are the same, and its decoder, which does not, then decodes
      // another picture than the encoder's): the column is then meaningless.
      const RgbImage black(w, h);
      const InterResult control =
          code_with_reference(frames[0].color, frames[1].color, black, mm::enc::av1_cq_level(q), speed);
      if (control.inter_bytes == ref.inter_bytes)
        std::printf(
            "# %s q%d: AV1_SET_REFERENCE had no effect on the encoder (a black reference codes the "
            "same %zu bytes)\n",
            name.c_str(), q, ref.inter_bytes);
      RgbImage error(w, h), rebuilt(w, h);
      for (std::size_t i = 0; i < error.pixels.size(); ++i)
        error.pixels[i] = clamp8(int(frames[1].color.pixels[i]) - int(prediction.pixels[i]) + 128);
      const auto residual = mm::enc::encode_keyframe(error, ks);
      const RgbImage err_dec = decode_intra(residual, w, h);
      for (std::size_t i = 0; i < rebuilt.pixels.size(); ++i)
        rebuilt.pixels[i] = clamp8(int(prediction.pixels[i]) + int(err_dec.pixels[i]) - 128);
      const double residual_db = mm::analysis::psnr(rebuilt, frames[1].color).rgb;
      std::printf("%s,%d,%d,%zu,%.3f,%.3f,%zu,%.3f,%zu,%.3f\n", name.c_str(), q, mm::enc::av1_cq_level(q),
                  intra.payload.size(), intra_db, pred_db, ref.inter_bytes, ref_db, residual.payload.size(),
                  residual_db);
      std::fflush(stdout);
      curve[0].push_back({double(intra.payload.size()), intra_db});
      curve[1].push_back({double(ref.inter_bytes), ref_db});
      curve[2].push_back({double(residual.payload.size()), residual_db});
    }
    for (int m = 1; m < 3; ++m) {
      const mm::bench::BdRate bd = mm::bench::bd_rate(curve[0], curve[m]);
      const std::string text = bd.ok() ? std::to_string(bd.percent) + " %" : bd.failure;
      std::printf("# %s: BD-rate of %s against intra: %s\n", name.c_str(), m == 1 ? "ref" : "residual",
                  text.c_str());
    }
  }
  return 0;
}
