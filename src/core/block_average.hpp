// The standard error of the mean of a correlated series (a tool's force,
// sampled far faster than the soil's failure cycle repeats) by block averages
// (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461, 1989): neighbouring samples
// are averaged in pairs again and again; once blocks are longer than the
// correlation time their means are independent and sd/sqrt(blocks) stops
// growing. Where the series is too short for that plateau, the estimate is a
// lower bound and says so. The plain sd/sqrt(n) of correlated samples would
// understate the error by sqrt(correlation time / sample interval).
#pragma once
#include <cstddef>
#include <vector>

namespace terron {

struct BlockedMean {
  double mean = 0;
  // The largest estimate over the block sizes that leave at least
  // kMinBlocks blocks (conservative: that maximum is biased up by about one
  // estimate's own error, ~18 % at 16 blocks); NaN for fewer samples.
  double standard_error = 0;
  std::size_t block_size = 1;  // samples per block where that maximum is
  std::size_t blocks = 0;
  // The estimate stopped growing: the last two admissible levels agree within
  // the last one's own error. Otherwise standard_error is a lower bound.
  bool converged = false;
  static constexpr std::size_t kMinBlocks = 16;
};

BlockedMean blocked_mean(const std::vector<double>& x);

// Is the series one steady state? Its first and second halves' means, each with its own
// block-average standard error, and whether they agree within kSigmas combined standard
// errors (3: a false alarm about 0.3 % of the time for a steady series). A series that
// changes state in its window (a block of soil thrown clear of a tool) fails it; so does one
// whose halves' errors are lower bounds more readily, which errs on the side of saying so.
// With too few samples for either half's error, `known` is false and `agree` true.
struct HalvesCheck {
  BlockedMean first, second;
  double gap_sigmas = 0;  // |second - first| / sqrt(se_1^2 + se_2^2)
  bool known = false, agree = true;
  static constexpr double kSigmas = 3.0;
};

HalvesCheck halves_check(const std::vector<double>& x);

}  // namespace terron
