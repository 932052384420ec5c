// The RD benchmark's text output: one table per path, the BD-rate summary,
// and a CSV of everything (for plotting elsewhere).
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "rd_point.h"

namespace rd {

void print_path_table(std::FILE* out, const PathResult& result);

// Path x peer: BD-rate of ours against the peer, with the PSNR interval used.
void print_bd_table(std::FILE* out, const std::vector<PathResult>& results,
                    const std::vector<std::string>& peers);

// One row per RD point (record "point"), per format ceiling ("ceiling") and per
// BD-rate ("bdrate"), all with the same columns; unused fields are empty.
void write_csv(const std::filesystem::path& file, const std::vector<PathResult>& results);

}  // namespace rd
