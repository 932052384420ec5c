// RD curves drawn with OpenCV: one panel per path (kbit/s on a log axis,
// RGB PSNR in dB), laid out as a grid in one PNG.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "rd_point.h"

namespace rd {

// `codecs` fixes the legend order and colours; throws if the PNG cannot be
// written.
void write_plot(const std::filesystem::path& file, const std::vector<PathResult>& results,
                const std::vector<std::string>& codecs);

}  // namespace rd
