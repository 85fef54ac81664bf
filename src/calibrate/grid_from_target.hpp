// The grids a calibration sweeps when its file gives none, made from the
// target. They are only where the sweep starts: a target the first box cannot
// reach grows it (sweep_stage.hpp, extend_towards_target), and the inversion's
// range check still applies to the value used, so a poor guess costs cases,
// not correctness. The relations below were measured on the calibration's own
// specimens (the 24 mm box of 1.0-1.5 mm grains settled at phi_mu 0.1 deg,
// contacts of 53.9 MPa, 30-90 kPa): BENCHMARKS.md, "Grids from the target".
#pragma once
#include <string>
#include <vector>

namespace terron {

// A cohesionless target's phi_mu grid: half, once and twice the phi_mu that
// phi = 20.8 + 0.80 phi_mu gives for the target (that phi_mu kept within 4-30
// deg). The line was measured on unbonded specimens settled at phi_mu 0.1 deg;
// their phi saturates near 40 deg above phi_mu 25 (BENCHMARKS.md, "A
// cohesionless target").
std::vector<double> friction_grid_from_target(double phi_deg);

// A bonded target's grids on the direct-shear route (t swept as an axis).
struct BondGridFromTarget {
  double tensile_to_cohesion = 0;  // t / c_mu at the centre
  std::vector<double> micro_friction_deg, micro_cohesion, tensile_strength;  // deg, Pa, Pa
};

// From two relations fitted through 34 bonded envelopes of three calibrations
// (two Table 1 seed sets and the loam, all at phi_mu 0.1 deg):
//   phi = 30.09 deg - 4.18 deg x t / c_mu   (residual sd 6.7 deg: one specimen each)
//   c   = 0.0382 c_mu + 0.0704 t            (through the origin; sd 11 kPa)
// t / c_mu follows from phi, kept within the 0.75-3.9 that was measured, and
// c_mu from c at that ratio; the grid is 0.85, 1, 1.15 c_mu by 0.78, 1, 1.22 t
// (the spacing of the files that were calibrated), each rounded to 1 kPa.
// phi_mu is 0.1 deg where the bonds at the measured ratios reach the target's
// phi (30.09 - 4.18 x 0.75 = 26.955 deg) and c is within the measured (40 kPa
// and up). Otherwise a second phi_mu, the one at which unbonded grains alone
// give the target (the cohesionless line, rounded to 1 deg, within 4-30 deg),
// so that the two bracket it: measured on the compacted clay (c 13.4 kPa),
// whose weak bonds gave phi 12 deg at phi_mu 0.1 and 32 deg at 9 deg.
BondGridFromTarget bond_grid_from_target(double phi_deg, double cohesion_pa);

// The two rules in words, from the same constants (calibration.json's settings).
std::string friction_grid_rule_text(bool cohesionless);
std::string bond_grid_rule_text();

}  // namespace terron
