// Decoder peak memory: mmdec decoding a whole stream (two arcs of the first
// path, AV1 keyframes as mmenc writes them by default) under /usr/bin/time -v.
#pragma once

#include <string>

#include "mmbench_options.h"

namespace mm::bench {

// Renders with mmscene, encodes with mmenc and decodes with mmdec from
// options.tool_dir, in `dir`, then prints what it measured.
void report_decoder_memory(const Options& options, const FrameSize& size, const std::string& dir);

}  // namespace mm::bench
