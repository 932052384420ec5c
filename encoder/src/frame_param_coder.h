// The encoder's half of coded frame params (spec.md 4.10, 11.12): for each
// frame of a face, in the order the frames are written, the coarsest steps
// that move no point by more than kParamErrorPx, and the params a decoder
// reads back when the exact ones are coded with them. The encoder then works
// with those, so what it measures is what a decoder shows.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "mm/bitstream/frame_params.h"
#include "mm/bitstream/syntax.h"

namespace mm::enc {

// A quarter of the 1/16 px that positions are rounded to.
inline constexpr double kParamErrorPx = 1.0 / 64.0;

// The steps (as shifts per class) for params that map a width x height
// source image: each class may move a point by a third of kParamErrorPx.
std::array<std::uint8_t, 3> param_shifts_for(const bs::ProjectiveParams& params, int width, int height);

class FrameParamCoder {
 public:
  FrameParamCoder(const bs::Face& face, int width, int height);
  // Replaces `params` (one per source, exact) by what the decoder reads and
  // returns the steps to write them with.
  std::array<std::uint8_t, 3> code(std::uint32_t t, std::uint32_t t2,
                                   std::vector<bs::ProjectiveParams>& params);

 private:
  bs::FaceParamState state_;
  int width_, height_;
};

}  // namespace mm::enc
