// Where every pixel of a source keyframe lands in other cameras, exactly
// (paper section 2.1, generalised to any number of targets). The morph map
// A->B is the displacement into B's camera.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "mm/encoder/source.h"

namespace mm::enc {

struct PixelTracks {
  int width = 0, height = 0, targets = 0;
  // Displacement from the pixel centre to its exact position in target k, at
  // [k * width * height + pixel].
  std::vector<glm::vec2> displacement;
  // A pixel is valid if it lies in front of every target camera.
  std::vector<std::uint8_t> valid;
  // The pixel's world position (direction, w = 0, for sky) for priorities.
  std::vector<glm::dvec4> world;
  // 1 / planar depth in the source camera; 0 for sky.
  std::vector<float> disparity;

  const glm::vec2& at(int target, std::size_t pixel) const {
    return displacement[std::size_t(target) * std::size_t(width) * std::size_t(height) + pixel];
  }
};

PixelTracks track_pixels(const SourceView& source, std::span<const Camera> targets);

}  // namespace mm::enc
