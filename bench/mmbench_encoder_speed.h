// Encoder speed on the arcs of one size: the morph-map part (encode_arc)
// and keyframe coding (AV1 intra) apart, beside x265 -preset medium on the
// same frames.
#pragma once

#include <string>
#include <utility>

#include "museum_arc.h"

namespace mm::bench {

class EncoderSpeed {
 public:
  EncoderSpeed(std::string dir, int reps) : dir_(std::move(dir)), reps_(reps) {}
  // Times encoding this arc and keeps its frames for x265.
  void add(const testing::MuseumArc& arc);
  // Runs x265 on every frame added and prints the figures.
  void report() const;

 private:
  std::string raw_file() const { return dir_ + "/x265_in.rgb"; }
  std::string dir_;
  int reps_;
  int width_ = 0, height_ = 0, arcs_ = 0, frames_ = 0, inbetweens_ = 0, keyframes_ = 0;
  double arc_ms_ = 0, keyframe_ms_ = 0;  // sums of per-arc / per-keyframe medians
};

}  // namespace mm::bench
