#include "calibrate/grid_from_target.hpp"

#include <algorithm>
#include <cmath>

#include "core/number_text.hpp"

namespace terron {

namespace {

// The cohesionless line phi = 20.8 + 0.80 phi_mu (BENCHMARKS.md, "A cohesionless target").
constexpr double kUnbondedPhiAtZeroDeg = 20.8, kUnbondedPhiPerDeg = 0.80;
// The bonded relations at phi_mu 0.1 deg (grid_from_target.hpp; BENCHMARKS.md).
constexpr double kBondedPhiAtNoTensile = 30.09, kBondedPhiPerRatio = 4.18;  // deg
constexpr double kRatioMeasuredMin = 0.75, kRatioMeasuredMax = 3.9;         // t / c_mu
constexpr double kCohesionPerMicroCohesion = 0.0382, kCohesionPerTensile = 0.0704;
// The files' phi_mu: the one the planes were measured at.
constexpr double kSettlingFrictionDeg = 0.1;
// The smallest envelope c the relations were fitted on: below it, weak bonds at
// phi_mu 0.1 deg gave phi 8-15 deg, not the relation's 26-28 (the compacted
// clay's sweep, BENCHMARKS.md), so phi is bracketed with phi_mu as well.
constexpr double kCohesionMeasuredMin = 40e3;  // Pa

double unbonded_micro_friction(double phi_deg) {
  return (phi_deg - kUnbondedPhiAtZeroDeg) / kUnbondedPhiPerDeg;
}

double round_to_kpa(double pa) { return 1e3 * std::round(pa / 1e3); }

std::vector<double> around(double centre, double low, double high) {
  return {round_to_kpa(low * centre), centre, round_to_kpa(high * centre)};
}

}  // namespace

std::vector<double> friction_grid_from_target(double phi_deg) {
  const double mid = std::clamp(unbonded_micro_friction(phi_deg), 4.0, 30.0);
  return {0.5 * mid, mid, 2.0 * mid};
}

BondGridFromTarget bond_grid_from_target(double phi_deg, double cohesion_pa) {
  BondGridFromTarget g;
  g.tensile_to_cohesion = std::clamp((kBondedPhiAtNoTensile - phi_deg) / kBondedPhiPerRatio,
                                     kRatioMeasuredMin, kRatioMeasuredMax);
  const double c_mu = round_to_kpa(
      cohesion_pa / (kCohesionPerMicroCohesion + kCohesionPerTensile * g.tensile_to_cohesion));
  const double t = round_to_kpa(g.tensile_to_cohesion * c_mu);
  g.micro_cohesion = around(c_mu, 0.85, 1.15);
  g.tensile_strength = around(t, 0.78, 1.22);
  g.micro_friction_deg = {kSettlingFrictionDeg};
  const double bonded_reach = kBondedPhiAtNoTensile - kBondedPhiPerRatio * kRatioMeasuredMin;
  if (phi_deg > bonded_reach || cohesion_pa < kCohesionMeasuredMin)
    g.micro_friction_deg.push_back(
        std::clamp(std::round(unbonded_micro_friction(phi_deg)), 4.0, 30.0));
  return g;
}

std::string friction_grid_rule_text(bool cohesionless) {
  const std::string line = "phi = " + number_text(kUnbondedPhiAtZeroDeg) + " + " +
                           number_text(kUnbondedPhiPerDeg) + " phi_mu";
  if (cohesionless)
    return "from the target (the file gave none): half, once and twice the phi_mu of " + line;
  return "from the target (the file gave none): " + number_text(kSettlingFrictionDeg) +
         " deg, and the phi_mu of " + line + " above " +
         number_text(kBondedPhiAtNoTensile - kBondedPhiPerRatio * kRatioMeasuredMin) +
         " deg or below c " + number_text(kCohesionMeasuredMin * 1e-3) + " kPa";
}

std::string bond_grid_rule_text() {
  return "from the target (the file gave none): t / c_mu from phi = " +
         number_text(kBondedPhiAtNoTensile) + " - " + number_text(kBondedPhiPerRatio) +
         " t / c_mu (within " + number_text(kRatioMeasuredMin) + "-" +
         number_text(kRatioMeasuredMax) + "), c_mu from c = " +
         number_text(kCohesionPerMicroCohesion) + " c_mu + " + number_text(kCohesionPerTensile) +
         " t; 0.85, 1, 1.15 c_mu by 0.78, 1, 1.22 t";
}

}  // namespace terron
