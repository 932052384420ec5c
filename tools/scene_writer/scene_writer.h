// Renders an mmscene sequence to a directory: transforms.json plus one PNG
// and one EXR per frame. Shared by the mmscene tool, tests and benchmarks.
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"

namespace mm::scene {

struct SequenceSettings {
  PathKind path = PathKind::orbit;
  int frames = 60;
  LatticeSize lattice;  // grid only
  RenderSettings render;
};

// Called after each frame is written, with the count done so far.
using ProgressFn = std::function<void(int done, int total)>;

// Writes DIR/images/frame_NNNNN.png, DIR/depth/frame_NNNNN.exr and, last,
// DIR/transforms.json, so a directory with a transforms.json is complete.
void write_sequence(const std::filesystem::path& dir, const SequenceSettings& settings,
                    const ProgressFn& progress = {});

// The same for exactly these cameras (mmscene --cameras), each with its own
// intrinsics in its frame; render's width and height are the image size.
void write_cameras(const std::filesystem::path& dir, const std::vector<Camera>& cameras,
                   const RenderSettings& render, const ProgressFn& progress = {});

}  // namespace mm::scene
