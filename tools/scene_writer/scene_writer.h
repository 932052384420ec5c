// Renders an mmscene sequence to a directory: transforms.json plus one PNG
// and one EXR per frame. Shared by the mmscene tool, tests and benchmarks.
#pragma once

#include "common/frame_list.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"

namespace mm::scene {

// Rendering less (issue 18). A frame not rendered is only a camera in
// transforms.json: no file_path, no depth_file_path, no files.
struct FrameSubset {
  // mmscene --only-frames: only these frame indices (sorted, unique); none:
  // every frame.
  std::optional<std::vector<int>> only_frames;
  // mmscene --pixels: if set, frame i is rendered only if DIR/frame_NNNNN.png
  // exists (8-bit grey, the frame's size, nonzero = render this pixel), and
  // only its masked pixels; images are RGBA, alpha 0 (colour 0, depth +inf)
  // where not rendered.
  std::optional<std::filesystem::path> pixel_masks;
};

// What was rendered: per frame of the sequence, whether and how many primary
// rays (RenderedFrame::rays).
struct SubsetReport {
  std::vector<bool> rendered;
  std::vector<std::uint64_t> rays;
  std::vector<std::uint64_t> masked_pixels;  // pixels rendered per frame
  std::uint64_t total_rays = 0;
  int frames_rendered = 0;
};

// "0,8,16" or "0-4,9", as every tool takes frame lists (common/frame_list.h).
using cli::parse_frame_list;

struct SequenceSettings {
  PathKind path = PathKind::orbit;
  int frames = 60;
  LatticeSize lattice;  // grid only
  RenderSettings render;
  FrameSubset subset;
};

// Called after each frame is written, with the count done so far.
using ProgressFn = std::function<void(int done, int total)>;

// Writes DIR/images/frame_NNNNN.png, DIR/depth/frame_NNNNN.exr and, last,
// DIR/transforms.json, so a directory with a transforms.json is complete.
SubsetReport write_sequence(const std::filesystem::path& dir, const SequenceSettings& settings,
                            const ProgressFn& progress = {});

// The same for exactly these cameras (mmscene --cameras), each with its own
// intrinsics in its frame; render's width and height are the image size.
SubsetReport write_cameras(const std::filesystem::path& dir, const std::vector<Camera>& cameras,
                           const RenderSettings& render, const ProgressFn& progress = {},
                           const FrameSubset& subset = {});

}  // namespace mm::scene
