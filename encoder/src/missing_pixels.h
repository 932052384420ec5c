// The pixels of a frame that was not rendered which morphing cannot make
// (paper 2.3.2, 4.5: "render only those missing pixels"), judged on the
// synthesis the decoder will show.
#pragma once

#include "mm/core/synthesize.h"
#include "mm/encoder/sequence_encoder.h"

namespace mm::enc {

// From a two-source synthesis still held in `scratch`: holes (neither
// source's blocks reached the pixel; the fill guessed) and pixels both
// sources cover that differ by more than `levels` in some channel (shading
// that depends on the view, or a surface one source places wrongly). A face
// without blocks (copied) has neither.
MissingPixels missing_pixels(const core::SynthesisStats& stats, const core::SynthesisScratch& scratch,
                             int levels);

}  // namespace mm::enc
