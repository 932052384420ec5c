// Reads an input sequence: transforms.json (nerfstudio style) plus the colour
// and depth images it names. Everything is validated; any problem throws
// InputError with a message that names the file and, where there is one, the
// frame, e.g. "scene/transforms.json: frame 3: transform_matrix is singular".
#pragma once

#include <cstddef>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mm/common/camera.h"
#include "mm/common/image.h"

namespace mm::input {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class DepthKind { planar, ray };

struct FrameInfo {
  // Resolved against the json's directory; empty when the frame names none:
  // a frame that was not rendered (no colour), or whose depth was not either.
  std::filesystem::path image_path;
  std::filesystem::path depth_path;
  bool rendered() const { return !image_path.empty(); }
  Camera camera;
  int lattice_col = -1;  // from "lattice_index": [col, row], for 2D lattices
  int lattice_row = -1;
};

struct SequenceInfo {
  std::filesystem::path json_path;
  int width = 0;
  int height = 0;
  DepthKind depth_kind = DepthKind::planar;
  // Depths beyond `far` (and 0, and inf) are background; +inf when not given.
  double far = std::numeric_limits<double>::infinity();
  double depth_scale = 1.0;  // metres per unit of the depth file (16-bit PNG needs it)
  std::vector<FrameInfo> frames;
};

struct FrameData {
  RgbImage color;
  DepthImage depth;  // planar depth; background is kSkyDepth (+inf)
  // load_frame with `alpha`: the image's alpha channel. Pixels where it is 0
  // are not part of the object: depth kTransparentDepth, colour 0.
  std::vector<std::uint8_t> alpha;
};

// Parses and validates transforms.json only; images are read per frame. A
// frame without "file_path" is a camera (and, with "depth_file_path", its
// depth): it was not rendered, and the encoder synthesises it.
SequenceInfo read_sequence(const std::filesystem::path& transforms_json);
// The cameras of a transforms.json-style file alone (mmdec --camera, mmscene
// --cameras): frames need no file_path or depth_file_path (image_path and
// depth_path stay empty), and the size must then be given ("w", "h").
SequenceInfo read_cameras(const std::filesystem::path& transforms_json);

// Reads and validates frame `index`'s colour and depth (an error for a frame
// without either).
// `alpha`: also its alpha channel (a sprite; an image without one is an
// error).
FrameData load_frame(const SequenceInfo& sequence, std::size_t index, bool alpha = false);
// Frame `index`'s depth alone, as planar depth (a frame whose colour was not
// rendered may still have it: depth is a cheap pass).
DepthImage load_depth(const SequenceInfo& sequence, std::size_t index);

}  // namespace mm::input
