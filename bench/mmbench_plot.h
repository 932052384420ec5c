// mmbench's chart: time per in-between frame (log scale) against PSNR, one
// panel per size, every method, the floor and the Pareto front.
#pragma once

#include <string>
#include <vector>

#include "mmbench_result.h"

namespace mm::bench {

// `combined`: the paths combined (combine_paths). Throws if it cannot write.
void write_plot(const std::string& file, const std::vector<Measurement>& combined);

}  // namespace mm::bench
