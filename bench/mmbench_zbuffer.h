// Peer "zbuffer": the paper's basic method, per-pixel morph maps drawn with a
// Z-buffer (mm::enc::zbuffer_warp), blended and hole-filled as the decoder
// does; the maps are made once per arc and not timed, as the encoder would.
// `t` is the codec's t per in-between (1/65536), so both blend alike.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mmbench_result.h"
#include "museum_arc.h"

namespace mm::bench {

Measurement measure_zbuffer(const testing::MuseumArc& arc, const std::string& path,
                            const std::vector<std::uint32_t>& t, int reps, double floor_ms);

}  // namespace mm::bench
