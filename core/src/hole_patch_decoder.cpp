#include "mm/core/hole_patch_decoder.h"

#include <algorithm>
#include <cstring>

#include "mm/core/keyframe_decoder.h"

namespace mm::core {

MosaicSize patch_mosaic_size(std::uint32_t tile_count, int tile_log2) {
  const std::uint32_t columns = bs::patch_mosaic_columns(tile_count);
  const std::uint32_t rows = (tile_count + columns - 1) / columns;
  return {int(columns << tile_log2), int(rows << tile_log2)};
}

bool apply_hole_patch(const bs::HolePatch& patch, RgbImage& frame, RgbImage& scratch, std::string& error,
                      int threads) {
  const int side = 1 << patch.tile_log2;
  const MosaicSize size = patch_mosaic_size(std::uint32_t(patch.tiles.size()), patch.tile_log2);
  if (!decode_keyframe(patch.keyframe_codec, patch.payload.data(), patch.payload.size(), size.width,
                       size.height, scratch, error, threads)) {
    error = "hole patch of frame " + std::to_string(patch.frame_index) + ": " + error;
    return false;
  }
  const std::uint32_t across = bs::patch_tiles_across(std::uint32_t(frame.width), patch.tile_log2);
  const std::uint32_t columns = bs::patch_mosaic_columns(std::uint32_t(patch.tiles.size()));
  for (std::size_t i = 0; i < patch.tiles.size(); ++i) {
    // read_patch() has checked every index against the tile grid.
    const int x0 = int(patch.tiles[i] % across) * side, y0 = int(patch.tiles[i] / across) * side;
    const int mx = int(i % columns) * side, my = int(i / columns) * side;
    const int w = std::min(side, frame.width - x0), h = std::min(side, frame.height - y0);
    for (int y = 0; y < h; ++y) std::memcpy(frame.at(x0, y0 + y), scratch.at(mx, my + y), std::size_t(w) * 3);
  }
  return true;
}

}  // namespace mm::core
