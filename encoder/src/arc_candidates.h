// The first stages of an arc's encoding: both keyframes tracked into every
// camera of the arc, each source's morph map cut into quadtree blocks (paper
// 2.4.1) and each block's trajectory in t fitted (paper 2.2).
#pragma once

#include <array>
#include <vector>

#include "mm/encoder/arc_encoder.h"
#include "mm/encoder/correspondence.h"
#include "quadtree.h"
#include "trajectory_fit.h"

namespace mm::enc {

// Source 0 (keyframe A) and source 1 (keyframe B), each tracked into every
// in-between camera and then into the other keyframe's, as
// fit_frame_parameters() expects.
using ArcTracks = std::array<PixelTracks, 2>;

ArcTracks track_arc(const SourceView& a, const SourceView& b, const std::vector<Camera>& inbetween);

// True when no pixel of either source moves by 1/32 px or more: a still
// camera, which needs no blocks at all.
bool is_still(const ArcTracks& tracks);

// A block that may be sent, before quantisation.
struct ArcCandidate {
  QuadBlock quad;
  int source = 0;
  Trajectory fit;
  // The projective model's largest miss over the in-between frames, px (set
  // by choose_arc_motion() where that model is possible).
  double projective_error = 0;
};

// The quadtree blocks of both sources (source 0 first) that land in some
// in-between frame, each with its trajectory fitted to its mean exact
// displacements. `t`: each in-between frame's fitted t.
std::vector<ArcCandidate> arc_candidates(const SourceView& a, const SourceView& b, const ArcTracks& tracks,
                                         const std::vector<double>& t, const ArcSettings& settings);

}  // namespace mm::enc
