// How far the blocks of a stream's faces move between two instants, read
// from the stream itself (the block lists and their motion, spec.md 5.1), for
// the adaptive motion blur of paper 4.2: "the sampling rate is determined by
// the largest offset vector from the morph map". Tool-side: it parses the
// stream with the bitstream library and evaluates the decoder's displacement
// rules, so the public decoder API does not grow.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mm/bitstream/stream.h"

namespace mm::cli {

class MotionExtent {
 public:
  // `data` must outlive the object (the face chunks are parsed from it on
  // first use).
  bool open(const std::uint8_t* data, std::size_t size, std::string& error);

  // The largest distance, in pixels, that any drawn block of face `face`
  // travels while the view goes from t = ta to t = tb (1/65536, as
  // mmdec_synthesize takes them): the path length over `steps` equal steps
  // in t, per block, then the maximum over blocks. 0 for an unknown face.
  double largest_path(std::uint32_t face, std::uint32_t ta, std::uint32_t tb, int steps = 4);

 private:
  const bs::Face* face(std::uint32_t id);
  bs::StreamMap map_;
  std::map<std::uint32_t, bs::Face> faces_;
};

}  // namespace mm::cli
