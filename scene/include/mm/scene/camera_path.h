// The camera moves mmscene can render. Each is a pure function of the frame
// index, so any frame of a sequence can be re-rendered on its own.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mm/common/camera.h"

namespace mm::scene {

enum class PathKind { slide, orbit, dolly, pan, walk, still, grid };

// Parses "slide", "orbit", "dolly", "pan", "walk", "static" or "grid".
std::optional<PathKind> parse_path_kind(const std::string& name);
const char* path_kind_name(PathKind kind);

struct LatticeSize {
  int cols = 1;
  int rows = 1;
};

struct PathFrame {
  glm::dmat4 cam_to_world{1.0};
  int lattice_col = -1;  // only for PathKind::grid
  int lattice_row = -1;
};

// Horizontal field of view of every mmscene camera.
inline constexpr double kHorizontalFovDegrees = 60.0;

Intrinsics default_intrinsics(int width, int height);

// Camera poses for `frames` frames; a grid lays them out as lattice.cols x
// lattice.rows (row-major), and frames must equal cols * rows.
std::vector<PathFrame> make_camera_path(PathKind kind, int frames, LatticeSize lattice = {});

}  // namespace mm::scene
