// Peer "opencv-warpframe": OpenCV contrib's depth-image-based rendering.
// Each keyframe is forward-warped to the in-between camera with
// cv::rgbd::warpFrame (per pixel, its own Z-buffer, nearest pixel), the two
// results merged (the nearer depth wins), and the pixels neither reached
// filled by cv::inpaint (Telea, radius 3). One OpenCV thread, like the
// codec's one-thread rows.
#pragma once

#include <string>

#include "mmbench_result.h"
#include "museum_arc.h"

namespace mm::bench {

Measurement measure_warpframe(const testing::MuseumArc& arc, const std::string& path, int reps,
                              double floor_ms);

}  // namespace mm::bench
