#include "core/student_t.hpp"

#include <cstddef>
#include <limits>

namespace terron {

double student_t_95(double dof) {
  static const double table[30] = {6.314, 2.920, 2.353, 2.132, 2.015, 1.943, 1.895, 1.860,
                                   1.833, 1.812, 1.796, 1.782, 1.771, 1.761, 1.753, 1.746,
                                   1.740, 1.734, 1.729, 1.725, 1.721, 1.717, 1.714, 1.711,
                                   1.708, 1.706, 1.703, 1.701, 1.699, 1.697};
  if (!(dof >= 1)) return std::numeric_limits<double>::quiet_NaN();
  if (dof <= 30) {
    const std::size_t lo = std::size_t(dof) - 1;
    if (lo >= 29) return table[29];
    const double f = dof - double(lo + 1);
    return table[lo] + f * (table[lo + 1] - table[lo]);
  }
  // Beyond 30 the quantile is close to linear in 1/dof: 1.697 at 30, 1.6449 at infinity.
  return 1.6449 + (table[29] - 1.6449) * 30.0 / dof;
}

}  // namespace terron
