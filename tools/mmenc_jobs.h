// mmenc --jobs N: a sequence encoded as closed segments in parallel on one
// machine (each exactly as `mmenc --frames A:B` would encode it) and joined
// in-process as mmcat joins them, so the output is byte-identical to the
// segments encoded one by one and joined with mmcat. --print-segments prints
// the same boundaries for scripts (scripts/mm-slurm-encode) and stops.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "mm/encoder/sequence_encoder.h"

namespace mm::cli {

struct MmencOptions;

// The keyframe spacing segments are measured in: --keyint N, or with
// --keyint auto/rd the longest arc the planner may choose (--max-keyint).
int segment_spacing(const mm::enc::SequenceSettings& settings);

// Inclusive frame ranges [first, last] covering 0..frames-1 in order: at
// most `wanted` segments, each at least `min_frames` long (one segment when
// the input is shorter than two), starting on multiples of `align` (--keyint
// N: a boundary falls where a keyframe would be anyway; 1 with --keyint
// auto or rd, whose keyframes go where the content asks).
std::vector<std::pair<std::uint32_t, std::uint32_t>> plan_segments(std::size_t frames, int wanted, int align,
                                                                   int min_frames);

// Encodes frames [first, first + count) as a closed segment (what
// `mmenc --frames first:first+count-1` writes) and fills `stats`.
using SegmentEncoder =
    std::function<std::vector<std::uint8_t>(std::size_t first, std::size_t count, mm::enc::SequenceStats&)>;

// --jobs / --segments / --print-segments for an input of `frames` frames.
// The exit status; throws on an unwritable output.
int encode_segments(const MmencOptions& o, std::size_t frames, const SegmentEncoder& encode_one);

}  // namespace mm::cli
