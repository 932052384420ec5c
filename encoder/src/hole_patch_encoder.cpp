#include "hole_patch_encoder.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "mm/core/hole_patch_decoder.h"
#include "mm/core/keyframe_decoder.h"

namespace mm::enc {
namespace {

double sse(const RgbImage& a, const RgbImage& b, int x0, int y0, int w, int h, int bx = -1, int by = -1) {
  if (bx < 0) bx = x0, by = y0;
  double s = 0;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* p = a.at(x0, y0 + y);
    const std::uint8_t* q = b.at(bx, by + y);
    for (int i = 0; i < 3 * w; ++i) {
      const int d = int(p[i]) - int(q[i]);
      s += double(d * d);
    }
  }
  return s;
}

double image_sse(const RgbImage& a, const RgbImage& b) {
  return sse(a, b, 0, 0, a.width, a.height);
}

RgbImage decode(const EncodedKeyframe& coded, int width, int height) {
  RgbImage out;
  std::string error;
  if (!core::decode_keyframe(coded.codec, coded.payload.data(), coded.payload.size(), width, height, out,
                             error))
    throw std::runtime_error("hole patch: the encoder's own mosaic does not decode: " + error);
  return out;
}

struct Tile {
  std::uint32_t index;
  int x, y, w, h;
  double sse;
};

// The tiles in a mosaic (spec.md 5.7), each slot filled past the frame's edge
// by repeating the last row and column, which costs the codec least.
RgbImage pack(const std::vector<Tile>& tiles, const RgbImage& truth, int tile_log2) {
  const int side = 1 << tile_log2;
  const core::MosaicSize size = core::patch_mosaic_size(std::uint32_t(tiles.size()), tile_log2);
  const std::uint32_t columns = bs::patch_mosaic_columns(std::uint32_t(tiles.size()));
  RgbImage mosaic(size.width, size.height);
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const Tile& t = tiles[i];
    const int mx = int(i % columns) * side, my = int(i / columns) * side;
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x)
        std::copy_n(truth.at(t.x + std::min(x, t.w - 1), t.y + std::min(y, t.h - 1)), 3,
                    mosaic.at(mx + x, my + y));
  }
  return mosaic;
}

bool has_hole(const std::uint8_t* holes, int width, int x0, int y0, int w, int h) {
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x)
      if (holes[std::size_t(y) * std::size_t(width) + std::size_t(x)]) return true;
  return false;
}

// The estimate: every tile (with `holes`, every tile with a hole) that pays
// when what it saves, less what coding it still misses, is worth more than
// its bits at the codec's average rate.
std::vector<Tile> promising_tiles(const RgbImage& decoded, const RgbImage& truth, const std::uint8_t* holes,
                                  const HolePatchPrice& price, int tile_log2) {
  const int side = 1 << tile_log2;
  const std::uint32_t across = bs::patch_tiles_across(std::uint32_t(decoded.width), tile_log2);
  const std::uint32_t down = bs::patch_tiles_across(std::uint32_t(decoded.height), tile_log2);
  std::vector<Tile> tiles;
  for (std::uint32_t ty = 0; ty < down; ++ty)
    for (std::uint32_t tx = 0; tx < across; ++tx) {
      Tile t{ty * across + tx, int(tx) * side, int(ty) * side, 0, 0, 0};
      t.w = std::min(side, decoded.width - t.x);
      t.h = std::min(side, decoded.height - t.y);
      if (holes && !has_hole(holes, decoded.width, t.x, t.y, t.w, t.h)) continue;
      t.sse = sse(decoded, truth, t.x, t.y, t.w, t.h);
      const double px = double(t.w) * t.h;
      if (t.sse - price.coded_sse_per_px * px > price.lambda * price.bits_per_px * px) tiles.push_back(t);
    }
  return tiles;
}

// A patch of `tiles` coded, and what it measurably does.
struct CodedTiles {
  bs::HolePatch patch;
  double bits = 0;  // payload plus about two bytes of header per tile index
  double sse_before = 0, sse_after = 0;
  std::vector<Tile> worth_keeping;  // tiles whose saving beats their share of the bits
};

CodedTiles code_tiles(std::uint32_t frame_index, const std::vector<Tile>& tiles, const RgbImage& truth,
                      const KeyframeSettings& settings, const HolePatchPrice& price, int tile_log2) {
  const int side = 1 << tile_log2;
  CodedTiles c;
  c.patch.frame_index = frame_index;
  c.patch.tile_log2 = std::uint8_t(tile_log2);
  for (const Tile& t : tiles) c.patch.tiles.push_back(t.index);
  const RgbImage mosaic = pack(tiles, truth, tile_log2);
  const EncodedKeyframe coded = encode_keyframe(mosaic, settings);
  c.patch.keyframe_codec = coded.codec;
  c.patch.payload = coded.payload;
  const RgbImage back = decode(coded, mosaic.width, mosaic.height);
  c.bits = 8.0 * double(coded.payload.size() + 2 * tiles.size() + 14);
  const double bits_per_tile = c.bits / double(tiles.size());
  const std::uint32_t columns = bs::patch_mosaic_columns(std::uint32_t(tiles.size()));
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const Tile& t = tiles[i];
    const double coded_sse =
        sse(back, truth, int(i % columns) * side, int(i / columns) * side, t.w, t.h, t.x, t.y);
    c.sse_before += t.sse;
    c.sse_after += coded_sse;
    if (t.sse - coded_sse > price.lambda * bits_per_tile) c.worth_keeping.push_back(t);
  }
  return c;
}

}  // namespace

HolePatchPrice measure_hole_patch_price(const RgbImage& keyframe, const KeyframeSettings& settings,
                                        double lambda_scale) {
  const double pixels = double(keyframe.width) * keyframe.height;
  const EncodedKeyframe coded = encode_keyframe(keyframe, settings);
  HolePatchPrice price;
  price.bits_per_px = 8.0 * double(coded.payload.size()) / pixels;
  if (settings.lossless) {
    price.lambda = lambda_scale;
    return price;
  }
  const double d = image_sse(decode(coded, keyframe.width, keyframe.height), keyframe);
  price.coded_sse_per_px = d / pixels;
  KeyframeSettings other = settings;
  other.quality = settings.quality <= 90 ? settings.quality + 10 : settings.quality - 10;
  const EncodedKeyframe coded2 = encode_keyframe(keyframe, other);
  const double d2 = image_sse(decode(coded2, keyframe.width, keyframe.height), keyframe);
  const double dr = 8.0 * (double(coded2.payload.size()) - double(coded.payload.size()));
  // The slope of the codec's distortion-rate curve; a flat or inverted pair
  // (tiny images) falls back to one unit of error per bit.
  const double slope = dr != 0 ? (d - d2) / dr : 0;
  price.lambda = (slope > 0 ? slope : 1.0) * lambda_scale;
  return price;
}

std::optional<bs::HolePatch> choose_hole_patch(std::uint32_t frame_index, const RgbImage& decoded,
                                               const RgbImage& truth, const std::uint8_t* holes,
                                               const KeyframeSettings& settings, const HolePatchPrice& price,
                                               int tile_log2, HolePatchDecision& decision) {
  decision = HolePatchDecision{};
  std::vector<Tile> tiles = promising_tiles(decoded, truth, holes, price, tile_log2);
  decision.candidates = tiles.size();
  // Then the truth: code the candidates, keep those whose measured saving
  // beats their share of the measured bits, and code the keepers again; send
  // the patch only if the whole still pays.
  for (int round = 0; round < 2 && !tiles.empty(); ++round) {
    CodedTiles coded = code_tiles(frame_index, tiles, truth, settings, price, tile_log2);
    if (coded.worth_keeping.size() == tiles.size() || round == 1) {
      if (coded.sse_before - coded.sse_after <= price.lambda * coded.bits) return std::nullopt;
      decision.sse_before = coded.sse_before;
      decision.sse_after = coded.sse_after;
      decision.bits = std::size_t(coded.bits);
      return std::move(coded.patch);
    }
    tiles = std::move(coded.worth_keeping);
  }
  return std::nullopt;
}

}  // namespace mm::enc
