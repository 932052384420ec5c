// A small museum stream from the encoder, for the streaming API tests.
#pragma once

#include <cstdint>
#include <vector>

#include "mm/encoder/sequence_encoder.h"
#include "museum_source.h"

namespace mm::testing {

// 17 frames of 96 x 64, keyframes 6 apart (so several faces with
// in-betweens), AV1 keyframes, and hole patches where the encoder sends them.
inline const std::vector<std::uint8_t>& museum_stream() {
  static const std::vector<std::uint8_t> bytes = [] {
    const auto seq = render_museum_sequence(scene::PathKind::orbit, 40, 17, 96, 64);
    enc::SequenceSettings s;
    s.keyint = 6;
    s.keyframe.lossless = false;
    enc::SequenceStats stats;
    return enc::encode_sequence(seq->source(), s, stats);
  }();
  return bytes;
}

}  // namespace mm::testing
