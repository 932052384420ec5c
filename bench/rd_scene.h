// The test material of the RD benchmark: one mmscene render per camera path,
// its original PNGs loaded once (the reference for every codec), and the
// ffmpeg input arguments that feed those same PNGs to the peers.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "rd_frames.h"

namespace rd {

struct SceneRequest {
  std::string path;  // mmscene --path
  int width = 640, height = 360, frames = 96;
  int supersample = 1;  // mmscene --supersample: K x K samples per pixel (1: aliased, as the default)
  double fps = 30;
};

struct Scene {
  std::filesystem::path dir;         // mmscene's output directory
  std::filesystem::path transforms;  // dir/transforms.json
  std::vector<std::filesystem::path> images;
  // "-framerate F -start_number S -i 'DIR/images/frame_%05d.png'": ffmpeg's
  // image2 reader over exactly the files of transforms.json, in its order.
  std::string ffmpeg_input;
  Frames reference;  // the PNGs, R G B
};

// Renders `request` with `mmscene` into `dir` and loads it. With `reuse`, an
// existing render in `dir` made by mmscene with the same path, size, frame
// count and supersampling is used instead of rendering again. Throws std::runtime_error on any
// failure (naming the command or file), including frame names ffmpeg's image2
// pattern cannot express.
Scene prepare_scene(const std::filesystem::path& mmscene, const SceneRequest& request,
                    const std::filesystem::path& dir, bool reuse);

}  // namespace rd
