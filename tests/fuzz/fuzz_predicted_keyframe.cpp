// libFuzzer target: predicted keyframes (keyframe_codec 2, bitstream 2.2,
// spec.md 5.6.3). The payload parser, mm::bs::read_predicted_keyframe, on
// arbitrary bytes; what it accepts must be what it read (in range, the
// residual the rest of the payload) and write back to the same bytes. The
// prediction is then made from a fixed patterned reference through a fixed
// geometry (or none: a copy) at the payload's ref_params, as a decoder makes
// it (core::predict_keyframe: one planar source, bilinear, holes filled),
// with fresh and reused scratch and two threads, which must agree; and the
// residual is added (core::add_keyframe_residual), which must be the
// prediction plus the residual decoded alone (mod 256, or offset by 128 and
// clamped) or fail with a "residual: " message, leaving its output alone.
//
// Input: 3 parameter bytes (width - 1 and height - 1, each taken modulo 64;
// flags: bit 0 plain, bit 1 a reference geometry without blocks), then the
// payload; plain: its first 101 bytes as they are, then the residual's
// content (a lossless residual's planes), which the harness puts into a
// zstd frame. A stream (it starts with the signature; its checksums are
// repaired) gives its codec 2 NODE payloads at its frame size (up to 64 x
// 64), each predicted through its reference's GEOM when that parses.
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/bitstream/predicted_keyframe.h"
#include "mm/core/keyframe_decoder.h"
#include "mm/core/predicted_keyframe.h"
#include "mm/core/synthesize.h"

namespace {

using mm::bs::Block;
using mm::bs::NodeGeometry;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz: %s\n", what);
  std::abort();
}

constexpr std::size_t kParamBytes = 3;
constexpr std::uint32_t kMaxSide = 64;

mm::RgbImage pattern(int width, int height) {
  mm::RgbImage img{width, height};
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::uint8_t((i * 2654435761u) >> 13);
  return img;
}

// The fixed geometry: 4x4 planes (clipped at the edges) of varying disparity
// and gradients, every fifth one absent, in drawing order as read_geometry
// returns them (written and read back).
NodeGeometry fixed_geometry(std::uint32_t width, std::uint32_t height) {
  NodeGeometry g;
  g.max_block_log2 = 2;
  g.precision_shift = 2;
  int k = 0;
  for (std::uint32_t y = 0; y < height; y += 4)
    for (std::uint32_t x = 0; x < width; x += 4, ++k) {
      if (k % 5 == 4) continue;
      Block b;
      b.x = std::uint16_t(x);
      b.y = std::uint16_t(y);
      b.size_log2 = 2;
      b.disparity = b.parallax = std::uint16_t((k * 7919) % 65536);
      b.gradient_x = (k % 3 - 1) * 40000;
      b.gradient_y = (k % 4 - 2) * 30000;
      g.blocks.push_back(b);
    }
  const std::vector<std::uint8_t> bytes = mm::bs::write_geometry(g, width, height);
  NodeGeometry back;
  std::string error;
  if (!mm::bs::read_geometry(bytes.data(), bytes.size(), width, height, 1, back, error))
    fail("the fixed geometry does not read back");
  return back;
}

void exercise(const std::uint8_t* data, std::size_t size, std::uint32_t width, std::uint32_t height,
              const NodeGeometry& geometry) {
  const mm::fuzz::HeapBytes payload(data, size);
  mm::bs::PredictedKeyframe k;
  std::string error;
  if (!mm::bs::read_predicted_keyframe(payload.data(), payload.size(), k, error)) {
    if (error.rfind("predicted keyframe: ", 0) != 0)
      fail("read_predicted_keyframe failed without its prefix");
    return;
  }
  if (size < mm::bs::kPredictedHeaderSize || !mm::bs::projective_params_valid(k.ref_params) ||
      k.residual_codec > 1 || k.ref_node_id != mm::fuzz::le32(payload.data()) ||
      k.residual != payload.data() + mm::bs::kPredictedHeaderSize ||
      k.residual_size != size - mm::bs::kPredictedHeaderSize)
    fail("read_predicted_keyframe accepted what it should not, or misread it");
  const std::vector<std::uint8_t> residual(k.residual, k.residual + k.residual_size);
  const std::vector<std::uint8_t> again =
      mm::bs::write_predicted_keyframe(k.ref_node_id, k.ref_params, k.residual_codec, residual);
  if (again.size() != size || std::memcmp(again.data(), payload.data(), size) != 0)
    fail("write_predicted_keyframe does not give the payload back");

  const int w = int(width), h = int(height);
  const mm::RgbImage reference = pattern(w, h);
  mm::core::SynthesisScratch scratch;
  mm::RgbImage prediction, reused, threaded;
  mm::core::predict_keyframe(reference, geometry, k.ref_params, scratch, prediction);
  mm::core::predict_keyframe(reference, geometry, k.ref_params, scratch, reused);
  mm::core::SynthesisScratch other;
  mm::core::predict_keyframe(reference, geometry, k.ref_params, other, threaded, 2);
  if (prediction.width != w || prediction.height != h || prediction.pixels.size() != std::size_t(w) * h * 3)
    fail("predict_keyframe made a picture of the wrong size");
  if (reused.pixels != prediction.pixels || threaded.pixels != prediction.pixels)
    fail("predict_keyframe depends on its scratch or its threads");
  if (geometry.blocks.empty() && prediction.pixels != reference.pixels)
    fail("a reference without blocks is not copied");

  mm::RgbImage out(1, 1);
  out.pixels = {1, 2, 3};
  const std::vector<std::uint8_t> untouched = out.pixels;
  if (!mm::core::add_keyframe_residual(prediction, k.residual_codec, k.residual, k.residual_size, out,
                                       error)) {
    if (error.rfind("residual: ", 0) != 0) fail("add_keyframe_residual failed without its prefix");
    if (out.width != 1 || out.height != 1 || out.pixels != untouched)
      fail("add_keyframe_residual changed its output on failure");
    return;
  }
  mm::RgbImage d;
  if (!mm::core::decode_keyframe(k.residual_codec, k.residual, k.residual_size, w, h, d, error))
    fail("a residual that adds does not decode alone");
  if (out.width != w || out.height != h || out.pixels.size() != prediction.pixels.size())
    fail("add_keyframe_residual made a picture of the wrong size");
  for (std::size_t i = 0; i < out.pixels.size(); ++i) {
    const int p = prediction.pixels[i], r = d.pixels[i];
    const int want =
        k.residual_codec == mm::core::kKeyframeLossless ? (p + r) & 255 : std::clamp(p + r - 128, 0, 255);
    if (out.pixels[i] != want) fail("the keyframe is not the prediction plus the residual");
  }
}

// Stream mode: every codec 2 NODE at the stream's size, through its
// reference's GEOM where that parses (else the fixed geometry).
void stream(const std::uint8_t* data, std::size_t size) {
  const mm::fuzz::HeapBytes copy(data, size);
  mm::fuzz::repair_checksums(copy.data(), copy.size());
  mm::bs::StreamMap map;
  std::string error;
  if (!mm::bs::scan_stream(copy.data(), copy.size(), map, error)) return;
  const mm::bs::SequenceHeader& hd = map.header;
  if (hd.width > kMaxSide || hd.height > kMaxSide) return;
  for (const mm::bs::ChunkRef& c : map.nodes) {
    mm::bs::Node node;
    if (!c.payload || !mm::bs::read_node(c, node, error, hd.alpha) ||
        node.keyframe_codec != mm::bs::kKeyframePredicted)
      continue;
    NodeGeometry g = fixed_geometry(hd.width, hd.height);
    if (node.payload.size() >= 4) {
      const std::uint32_t ref = mm::fuzz::le32(node.payload.data());
      NodeGeometry read;
      if (ref < map.geometries.size() && map.geometries[ref].payload &&
          mm::bs::read_geometry(map.geometries[ref], hd, read, error))
        g = std::move(read);
    }
    exercise(node.payload.data(), node.payload.size(), hd.width, hd.height, g);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (mm::fuzz::has_signature(data, size)) {
    stream(data, size);
    return 0;
  }
  if (size < kParamBytes) return 0;
  const std::uint32_t width = 1 + data[0] % kMaxSide, height = 1 + data[1] % kMaxSide;
  const bool plain = (data[2] & 1) != 0, no_blocks = (data[2] & 2) != 0;
  data += kParamBytes;
  size -= kParamBytes;
  const NodeGeometry geometry = no_blocks ? NodeGeometry{} : fixed_geometry(width, height);
  if (plain && size >= mm::bs::kPredictedHeaderSize) {
    std::vector<std::uint8_t> payload(data, data + mm::bs::kPredictedHeaderSize);
    const std::vector<std::uint8_t> frame =
        mm::fuzz::zstd_frame(data + mm::bs::kPredictedHeaderSize, size - mm::bs::kPredictedHeaderSize);
    payload.insert(payload.end(), frame.begin(), frame.end());
    exercise(payload.data(), payload.size(), width, height, geometry);
  } else {
    exercise(data, size, width, height, geometry);
  }
  return 0;
}
