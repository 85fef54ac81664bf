// The direct-shear route's relations and inversion. A bonded soil's envelope
// steepens with its bonds' strength (measured: phi 14-22 deg at c_mu 0.4 MPa,
// 33-37 deg at 0.7 MPa, phi_mu 0.1-1 deg), so phi is fitted on both micro
// parameters, and c keeps eq. 8's form:
//
//   phi = intercept + per_phi_mu phi_mu + per_c_mu c_mu      (a plane, OLS)
//   c   = c0 + (a phi_mu^2 + b) c_mu                          (eq. 8 with its intercept)
//
// The inversion looks for the target inside the swept box. Where the model
// cannot give both targets there (a plain bonded packing may not reach a
// low phi at a high c), it returns the closest point in units of the
// tolerances and says so; it never leaves the box unless extrapolation is
// allowed.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "calibrate/fits.hpp"

namespace terron {

struct FrictionPlane {
  double intercept = 0, per_phi_mu = 0, per_c_mu = 0;  // deg, deg/deg, deg/Pa
  double r2 = 0;
  std::vector<double> residuals;  // phi_i - plane(phi_mu_i, c_mu_i), deg
  std::size_t n = 0;
  double eval(double phi_mu_deg, double c_mu_pa) const {
    return intercept + per_phi_mu * phi_mu_deg + per_c_mu * c_mu_pa;
  }
};
// OLS through (phi_mu_i, c_mu_i, phi_i). Throws std::invalid_argument for
// fewer than 4 points, mismatched sizes, non-finite values, or points that do
// not span both directions (the plane is then undefined).
FrictionPlane fit_friction_plane(const std::vector<double>& phi_mu_deg,
                                 const std::vector<double>& c_mu_pa,
                                 const std::vector<double>& phi_deg);

// c at (phi_mu, c_mu) by the c relation of rel (eq. 8 with its intercept).
double cohesion_of(const CalibrationRelations& rel, double phi_mu_deg, double c_mu_pa);

struct ClosestInversion {
  Inversion inversion;
  double phi_predicted_deg = 0, c_predicted_pa = 0;  // the relations' values at the point
  // max(|phi - target| / friction tolerance, |c - target| / cohesion tolerance)
  // at the point: 0 where the relations meet the target exactly.
  double miss_in_tolerances = 0;
  bool reachable = true;  // the relations meet the target inside the box, to 0.1 tolerance
  std::string note;       // what was not reachable, and the closest values
};
// The (phi_mu, c_mu) inside the swept box of rel (or, with
// allow_extrapolation, a box four times as wide) that minimises the sum of
// the squared misses in units of the tolerances; the targets are shifted by
// -phi_offset and -c_offset first (the verification runs' mean residuals
// against the relations). A search on a grid refined twice: deterministic.
// Throws std::invalid_argument for non-finite input, tolerances <= 0 or an
// unset box.
ClosestInversion invert_closest(const FrictionPlane& plane, const CalibrationRelations& rel,
                                double target_phi_deg, double target_c_pa,
                                double friction_tolerance_deg, double cohesion_tolerance_pa,
                                bool allow_extrapolation, double phi_offset_deg = 0,
                                double c_offset_pa = 0);

}  // namespace terron
