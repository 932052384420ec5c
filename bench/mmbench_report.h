// What mmbench prints: the table of measurements, the Pareto front of time
// against PSNR per size, and the goals of issue 8 with their figures.
#pragma once

#include <vector>

#include "mmbench_result.h"

namespace mm::bench {

// `rows`: per path; `combined`: the paths combined (combine_paths).
void print_table(const std::vector<Measurement>& rows, const std::vector<Measurement>& combined);

// Per size: the combined rows no other is both faster and better than.
std::vector<Measurement> pareto_front(const std::vector<Measurement>& combined, int width, int height);
void print_pareto(const std::vector<Measurement>& combined);

void print_goals(const std::vector<Measurement>& combined);

}  // namespace mm::bench
