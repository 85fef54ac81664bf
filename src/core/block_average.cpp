#include "core/block_average.hpp"

#include <cmath>
#include <limits>

namespace terron {

namespace {

// sd / sqrt(n - 1) of the level's block means (the standard error of the
// mean if they were independent) and its own error, se / sqrt(2 (n - 1)).
void level_estimate(const std::vector<double>& x, double mean, double& se, double& err) {
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  const double n = double(x.size());
  se = std::sqrt(ss / n / (n - 1));
  err = se / std::sqrt(2 * (n - 1));
}

}  // namespace

BlockedMean blocked_mean(const std::vector<double>& samples) {
  BlockedMean r;
  double sum = 0;
  for (double v : samples) sum += v;
  r.mean = samples.empty() ? std::numeric_limits<double>::quiet_NaN() : sum / double(samples.size());
  r.standard_error = std::numeric_limits<double>::quiet_NaN();
  if (samples.size() < BlockedMean::kMinBlocks) return r;
  std::vector<double> x = samples;
  double prev_se = 0, last_se = 0, last_err = 0;
  int levels = 0;
  r.standard_error = 0;
  for (std::size_t size = 1; x.size() >= BlockedMean::kMinBlocks; size *= 2) {
    double se = 0, err = 0;
    level_estimate(x, r.mean, se, err);
    if (se >= r.standard_error) r.standard_error = se, r.block_size = size, r.blocks = x.size();
    prev_se = last_se, last_se = se, last_err = err, ++levels;
    // Pairs of neighbours; an odd last sample is left out (its weight in the
    // mean is already counted at level 0).
    std::vector<double> next(x.size() / 2);
    for (std::size_t i = 0; i < next.size(); ++i) next[i] = 0.5 * (x[2 * i] + x[2 * i + 1]);
    x.swap(next);
  }
  r.converged = levels >= 2 && std::abs(last_se - prev_se) <= last_err;
  return r;
}

HalvesCheck halves_check(const std::vector<double>& x) {
  HalvesCheck h;
  const auto mid = x.begin() + std::ptrdiff_t(x.size() / 2);
  h.first = blocked_mean(std::vector<double>(x.begin(), mid));
  h.second = blocked_mean(std::vector<double>(mid, x.end()));
  const double se = std::hypot(h.first.standard_error, h.second.standard_error);
  h.known = std::isfinite(se) && se > 0;
  if (!h.known) return h;
  h.gap_sigmas = std::abs(h.second.mean - h.first.mean) / se;
  h.agree = h.gap_sigmas <= HalvesCheck::kSigmas;
  return h;
}

}  // namespace terron
