// Bjøntegaard delta rate (G. Bjøntegaard, "Calculation of average PSNR
// differences between RD-curves", VCEG-M33, 2001): how much more or less rate
// a codec needs than a reference for the same quality, averaged over the PSNR
// interval both curves cover.
//
// Method (as in M33 and its common implementations): for each curve fit
// log(rate) as a cubic polynomial of PSNR by least squares over all of its
// points, integrate both polynomials over the overlapping PSNR interval
// [max of the two minima, min of the two maxima], and turn the mean log-rate
// difference into a percentage: 100 * (exp(mean(log r_test - log r_ref)) - 1).
// Negative means the test codec needs less rate than the reference.
//
// The polynomial is only trusted inside the interval, so nothing is
// extrapolated: curves that do not overlap in PSNR give no number at all.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace mm::bench {

struct RatePoint {
  double rate = 0;  // any positive unit, the same for both curves (kbit/s here)
  double psnr = 0;  // dB
};

struct BdRate {
  // Why there is no number: empty when `percent` is valid, otherwise e.g.
  // "no overlap" or "too few points".
  std::string failure;
  double percent = 0;               // test vs reference; negative = test smaller
  double psnr_lo = 0, psnr_hi = 0;  // the overlapping PSNR interval used, dB
  bool ok() const { return failure.empty(); }
};

// Each curve needs at least 4 points with finite, positive rate and finite
// PSNR, and at least 4 distinct PSNR values (a cubic has 4 coefficients);
// points failing that are ignored. Point order does not matter.
BdRate bd_rate(const std::vector<RatePoint>& reference, const std::vector<RatePoint>& test);

}  // namespace mm::bench
