// The draft of the file's pass on several beds of the same bin, each its own
// random packing (seeds seed, seed + 1, ...). One pass's block-average error
// holds the force's noise along its window only; the beds' spread holds that
// and the packing's own, so the mean over beds is given with the standard
// error of that spread.
#pragma once
#include <cstddef>
#include <vector>

namespace terron {

struct MeanOverBeds {
  std::size_t beds = 0;
  double mean = 0;
  double standard_error = 0;  // sd of the beds' means (n - 1) / sqrt(n); NaN for one bed
  double half_width_90 = 0;   // Student's t_95(n - 1) * standard_error; NaN for one bed
};

// The beds' mean drafts in; nothing (an empty list) is a zero-bed mean of 0 with NaN errors.
MeanOverBeds mean_over_beds(const std::vector<double>& bed_means);

}  // namespace terron
