// The codec under test: one arc encoded at one quadtree threshold, then its
// in-betweens decoded (synthesize only) in each resampling mode with one and
// two threads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mmbench_result.h"
#include "mmbench_stages.h"
#include "museum_arc.h"

namespace mm::bench {

// Encoder settings for every mm row: motion_model -1 (auto: whichever of
// the polynomial and projective models places the blocks closer), the rest
// as ArcSettings has them.
inline constexpr int kMotionModel = -1;

// Four rows: nearest and bilinear, 1 and 2 threads. `t_out`, if given,
// receives the encoder's t per in-between (1/65536); `stages`, if given,
// the time of each decoder stage in both modes.
std::vector<Measurement> measure_codec(const testing::MuseumArc& arc, const std::string& path,
                                       double threshold, int reps, double floor_ms,
                                       std::vector<std::uint32_t>* t_out = nullptr,
                                       std::vector<StageTimes>* stages = nullptr);

}  // namespace mm::bench
