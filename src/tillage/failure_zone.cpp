#include "tillage/failure_zone.hpp"

#include <cmath>

namespace terron {

FailureZoneFit failure_zone_fit(double edge_end_x, double depth, double failure_angle_deg,
                                double bin_length, double grain_diameter) {
  FailureZoneFit f;
  const double beta = failure_angle_deg * M_PI / 180.0;
  f.reach_m = edge_end_x + depth * std::cos(beta) / std::sin(beta);
  f.limit_m = bin_length - grain_diameter;
  f.holds = f.reach_m <= f.limit_m;
  return f;
}

}  // namespace terron
