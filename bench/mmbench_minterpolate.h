// Peer "minterpolate": ffmpeg's motion-compensated frame interpolation
// (mi_mode=mci, block motion search between the two frames) given the two
// keyframes alone. The keyframes go in as a 1 fps clip and the filter runs
// at fps=spacing, so output frame k is the view at t = k / spacing; the
// filter holds one frame back before it emits an interval, so keyframe B is
// sent twice (no new information). Scene-cut detection is off (scd=none):
// with it, a large camera move counts as a cut and the filter only repeats
// frames. The filter works in YUV, so the clip is converted to yuv444p and
// back (8 bits, no chroma subsampling).
#pragma once

#include <string>

#include "mmbench_result.h"
#include "museum_arc.h"

namespace mm::bench {

// decode_ms: the ffmpeg process's wall time (median) over the in-betweens
// it made; cpu_ms: its CPU time likewise; net_ms: the wall time less that of
// the identical pipeline with mi_mode=dup (process start, reading,
// conversions and output alone).
Measurement measure_minterpolate(const testing::MuseumArc& arc, const std::string& path,
                                 const std::string& dir, int reps, double floor_ms);

}  // namespace mm::bench
