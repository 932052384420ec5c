// Decodes frames of a whole stream held in memory, in any order: the record
// a frame names, then the nodes and face it needs (kept in small caches, so
// playing in order decodes each keyframe and block list once).
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "mm/bitstream/stream.h"
#include "mm/image.h"
#include "synthesize.h"

namespace mm::dec {

class StreamDecoder {
 public:
  // Copies the stream; validates the container and every frame record.
  bool open(const std::uint8_t* data, std::size_t size, std::uint64_t max_pixels, std::string& error);
  const bs::StreamMap& map() const { return map_; }
  int version_minor() const { return data_.size() > 9 ? data_[9] : 0; }

  bool decode_frame(std::uint32_t index, RgbImage& out, std::string& error);
  // `exact`: the frame's own projective params, if it carries them.
  bool synthesize_view(std::uint32_t face_id, std::uint32_t t, RgbImage& out, std::string& error,
                       const std::vector<bs::ProjectiveParams>* exact = nullptr, std::uint32_t t2 = 0);

  int threads = 1;

 private:
  const RgbImage* node_image(std::uint32_t id, std::string& error);
  const bs::Face* face(std::uint32_t id, std::string& error);

  std::vector<std::uint8_t> data_;
  bs::StreamMap map_;
  std::deque<std::pair<std::uint32_t, RgbImage>> nodes_;  // most recent last
  std::deque<std::pair<std::uint32_t, bs::Face>> faces_;
  SynthesisScratch scratch_;
  RgbImage mosaic_;  // a hole patch's decoded tiles
};

}  // namespace mm::dec
