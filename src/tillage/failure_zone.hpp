// Whether the bin holds the wedge model's failure zone to the end of the pass (issue 17:
// bin length against the size of the failure zone). The rupture plane leaves the cutting
// edge at the failure angle beta and meets the surface d cot(beta) ahead of it; at the end
// of the travel that point must lie at least one grain diameter short of the bin's end wall,
// or the wall props up the soil the reference assumes free to fail.
#pragma once

namespace terron {

struct FailureZoneFit {
  double reach_m = 0;  // x where the rupture plane meets the surface at the end of the travel
  double limit_m = 0;  // the bin's end less one grain diameter
  bool holds = true;
};

// edge_end_x: the cutting edge's x at the end of the travel [m]; depth: the cutting edge's
// depth [m]; failure_angle_deg: the reference's beta; bin_length [m]; grain_diameter [m].
FailureZoneFit failure_zone_fit(double edge_end_x, double depth, double failure_angle_deg,
                                double bin_length, double grain_diameter);

}  // namespace terron
