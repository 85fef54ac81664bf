#include "tillage/mean_over_beds.hpp"

#include <cmath>
#include <limits>

#include "core/student_t.hpp"

namespace terron {

MeanOverBeds mean_over_beds(const std::vector<double>& bed_means) {
  MeanOverBeds m;
  m.beds = bed_means.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.standard_error = m.half_width_90 = nan;
  if (m.beds == 0) return m;
  double sum = 0;
  for (double x : bed_means) sum += x;
  m.mean = sum / double(m.beds);
  if (m.beds < 2) return m;
  double ss = 0;
  for (double x : bed_means) ss += (x - m.mean) * (x - m.mean);
  const double n = double(m.beds);
  m.standard_error = std::sqrt(ss / (n - 1.0)) / std::sqrt(n);
  m.half_width_90 = student_t_95(n - 1.0) * m.standard_error;
  return m;
}

}  // namespace terron
