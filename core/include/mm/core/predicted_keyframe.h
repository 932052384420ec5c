// Predicted keyframes (spec.md 5.6.3): the prediction is the reference
// node's keyframe drawn through its geometry to this node's camera, as a
// planar face of one source would draw it (bilinear, holes filled); the
// keyframe is that prediction plus a residual image coded by keyframe codec
// 0 (added mod 256, so lossless streams stay exact) or 1 (offset by 128,
// clamped). A frame residual (spec.md 5.9) adds such a residual to a
// rectangle of a synthesised frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "mm/bitstream/fixed_point.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/bitstream/syntax.h"
#include "mm/common/image.h"
#include "mm/core/synthesize.h"

namespace mm::core {

// `reference` seen through `geometry` (the reference's GEOM) at
// `ref_params`. `threads` never changes the output.
void predict_keyframe(const RgbImage& reference, const bs::NodeGeometry& geometry,
                      const bs::ProjectiveParams& ref_params, SynthesisScratch& scratch, RgbImage& out,
                      int threads = 1);

// The residual of `truth` against `prediction` as an image for keyframe
// codec `residual_codec`: (truth - prediction) mod 256 for codec 0, and
// truth - prediction + 128 clamped to [0, 255] for codec 1.
RgbImage keyframe_residual(const RgbImage& truth, const RgbImage& prediction, std::uint8_t residual_codec);

// Decodes the residual (`size` bytes of codec `residual_codec`, a picture of
// the prediction's size) and adds it to `prediction`, giving `out`. On
// failure returns false, leaves `out` unchanged and sets `error`
// ("residual: " and the codec's message).
bool add_keyframe_residual(const RgbImage& prediction, std::uint8_t residual_codec, const std::uint8_t* data,
                           std::size_t size, RgbImage& out, std::string& error, int threads = 1);

// Adds a RESD chunk's residual to its rectangle of `frame` (spec.md 5.9).
// On failure returns false with `frame` unchanged and `error` set.
bool add_frame_residual(const bs::FrameResidual& residual, RgbImage& frame, std::string& error,
                        int threads = 1);

// The same, decoding the residual picture into `residual` (a decoder's
// scratch, so a sequence allocates it once rather than per frame).
bool add_keyframe_residual(const RgbImage& prediction, std::uint8_t residual_codec, const std::uint8_t* data,
                           std::size_t size, RgbImage& out, RgbImage& residual, std::string& error,
                           int threads = 1);
bool add_frame_residual(const bs::FrameResidual& residual, RgbImage& frame, RgbImage& residual_picture,
                        std::string& error, int threads = 1);

}  // namespace mm::core
