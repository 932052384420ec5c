// A keyframe as the encoder sees it: colour, planar depth (+inf for sky) and
// its camera. The encoder never owns these; the caller keeps them alive.
#pragma once

#include "mm/common/camera.h"
#include "mm/common/image.h"

namespace mm::enc {

struct SourceView {
  const RgbImage* color = nullptr;
  const DepthImage* depth = nullptr;
  Camera camera;
};

}  // namespace mm::enc
