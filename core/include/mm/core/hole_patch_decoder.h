// Sent pixels (spec.md 5.7): tiles of a face frame that the encoder coded
// because synthesis and hole fill got them wrong by more than they cost. The
// tiles arrive packed in a mosaic coded with a keyframe codec; applying a
// patch copies each tile's visible part over the synthesised frame.
#pragma once

#include <string>

#include "mm/bitstream/syntax.h"
#include "mm/common/image.h"

namespace mm::core {

struct MosaicSize {
  int width = 0, height = 0;
};

// The mosaic of a patch with `tile_count` tiles of side 1 << tile_log2. At
// most 2 * tile_count tiles, so at most twice the pixels of the tile grid.
MosaicSize patch_mosaic_size(std::uint32_t tile_count, int tile_log2);

// Decodes the patch's mosaic and copies its tiles into `frame` (the frame
// size of the stream). On failure returns false with `error` set; `frame` may
// then be partly patched. `scratch` holds the decoded mosaic between calls.
bool apply_hole_patch(const bs::HolePatch& patch, RgbImage& frame, RgbImage& scratch, std::string& error,
                      int threads = 1);

}  // namespace mm::core
