#include "calibrate/sweep_stage.hpp"

#include <algorithm>
#include <cstdio>

#include "core/error.hpp"

using nlohmann::json;

namespace terron {

json line_json(const LinearFit& f) {
  return {{"intercept", f.intercept},   {"slope", f.slope}, {"se_intercept", f.se_intercept},
          {"se_slope", f.se_slope},     {"r2", f.r2},       {"residuals", f.residuals},
          {"n", f.n}};
}

SweepResults run_sweep(const CalibrationSpec& spec, CaseRunner& runner, double E0, bool quiet) {
  const double ratio = spec.tensile_to_cohesion;
  SweepResults s;
  for (double f : spec.micro_friction_deg) {
    if (spec.cohesion_from_shear()) {
      for (double c : spec.micro_cohesion) s.shear_phi_mu.push_back(f), s.shear_c_mu.push_back(c);
    } else {
      s.shear_phi_mu.push_back(f), s.shear_c_mu.push_back(spec.shear_micro_cohesion);
    }
  }
  std::vector<LabCase> cases;
  for (std::size_t e = 0; e < s.shear_phi_mu.size(); ++e)
    for (double p : spec.normal_pressures)
      cases.push_back(make_lab_case(LabCase::Kind::shear, s.shear_phi_mu[e], s.shear_c_mu[e], p,
                                    E0, ratio, "sweep"));
  const std::size_t n_shear = cases.size();
  if (!spec.cohesion_from_shear())
    for (double f : spec.micro_friction_deg)
      for (double c : spec.micro_cohesion)
        cases.push_back(make_lab_case(LabCase::Kind::compression, f, c, 0.0, E0, ratio, "sweep"));
  if (!quiet) std::fprintf(stderr, "terron: calibrate: sweep of %zu cases\n", cases.size());
  const std::vector<LabCaseResult> r = runner.run(cases, "sweep");
  const std::size_t np = spec.normal_pressures.size(), nc = spec.micro_cohesion.size();
  for (std::size_t e = 0; e < s.shear_phi_mu.size(); ++e)
    s.shear.emplace_back(r.begin() + long(e * np), r.begin() + long((e + 1) * np));
  for (std::size_t i = 0; n_shear < r.size() && i < spec.micro_friction_deg.size(); ++i)
    s.compression.emplace_back(r.begin() + long(n_shear + i * nc),
                               r.begin() + long(n_shear + (i + 1) * nc));
  return s;
}

namespace {

// The c(c_mu) line at micro-friction i from the UCS through Mohr-Coulomb
// with that micro-friction's envelope phi (the paper's route); curves that
// passed no peak are left out.
LinearFit cohesion_line_from_compression(const CalibrationSpec& spec, const SweepResults& sweep,
                                         std::size_t i, double phi, double E0, SweepFits& f) {
  if (!(phi >= 0.0 && phi < 90.0))
    throw Error(spec.path + ": at micro-friction " + std::to_string(spec.micro_friction_deg[i]) +
                " deg the sweep's direct-shear envelope gives phi " + std::to_string(phi) +
                " deg, which has no Mohr circle through a UCS: the shear specimens are too small "
                "or the pressures too close for their scatter ([shear_specimen], [sweep] "
                "normal_pressures)");
  std::vector<double> cmu, used, cmacro(spec.micro_cohesion.size(), 0.0);
  for (std::size_t k = 0; k < spec.micro_cohesion.size(); ++k) {
    const LabCaseResult& r = sweep.compression[i][k];
    cmacro[k] = cohesion_from_ucs(r.peak, phi);
    if (r.youngs_modulus > 0) f.youngs_modulus_ratios.push_back(r.youngs_modulus / E0);
    if (r.peak_passed) cmu.push_back(spec.micro_cohesion[k]), used.push_back(cmacro[k]);
    else ++f.ucs_not_passed;
  }
  if (used.size() < 2)
    throw Error(spec.path + ": at micro-friction " + std::to_string(spec.micro_friction_deg[i]) +
                " deg only " + std::to_string(used.size()) +
                " compression case(s) passed a peak by [unconfined_compression] max_strain: the "
                "c(c_mu) line needs two (raise final_strain or max_strain)");
  f.macro_cohesion.push_back(cmacro);
  return fit_line(cmu, used);
}

// The c(c_mu) line at micro-friction i from the bonded envelopes' intercepts.
LinearFit cohesion_line_from_shear(const CalibrationSpec& spec, std::size_t i, SweepFits& f) {
  const std::size_t nc = spec.micro_cohesion.size();
  std::vector<double> c(nc);
  for (std::size_t k = 0; k < nc; ++k) c[k] = f.envelopes[i * nc + k].cohesion_pa;
  f.macro_cohesion.push_back(c);
  return fit_line(spec.micro_cohesion, c);
}

}  // namespace

SweepFits fit_sweep(const CalibrationSpec& spec, const SweepResults& sweep, double E0) {
  const std::size_t nf = spec.micro_friction_deg.size(), per = spec.shear_envelopes_per_friction();
  SweepFits f;
  for (std::size_t e = 0; e < sweep.shear.size(); ++e) {
    std::vector<double> sigma, tau;
    for (const LabCaseResult& r : sweep.shear[e])
      sigma.push_back(r.normal_stress_at_peak), tau.push_back(r.peak);
    f.envelopes.push_back(fit_mohr_coulomb(sigma, tau));
    f.envelope_phi_mu.push_back(sweep.shear_phi_mu[e]);
    f.envelope_c_mu.push_back(sweep.shear_c_mu[e]);
  }
  std::vector<double> phi_macro;  // per envelope
  for (const MohrCoulombFit& m : f.envelopes) phi_macro.push_back(m.phi_deg);
  std::vector<double> slope_c(nf);
  double c0 = 0;
  for (std::size_t i = 0; i < nf; ++i) {
    f.cohesion_lines.push_back(
        spec.cohesion_from_shear()
            ? cohesion_line_from_shear(spec, i, f)
            : cohesion_line_from_compression(spec, sweep, i, phi_macro[i * per], E0, f));
    slope_c[i] = f.cohesion_lines.back().slope;
    c0 += f.cohesion_lines.back().intercept / double(nf);
  }
  for (double r : f.youngs_modulus_ratios)
    f.youngs_modulus_ratio_mean += r / double(f.youngs_modulus_ratios.size());
  CalibrationRelations& rel = f.relations;
  // Eq. 7 through every envelope: on the direct-shear route each
  // micro-friction has one per c_mu, and the line is their mean trend.
  rel.phi_of_phimu = fit_line(f.envelope_phi_mu, phi_macro);
  rel.slope_of_phimu = fit_slope_vs_friction(spec.micro_friction_deg, slope_c);
  const auto [fmin, fmax] =
      std::minmax_element(spec.micro_friction_deg.begin(), spec.micro_friction_deg.end());
  const auto [cmin, cmax] =
      std::minmax_element(spec.micro_cohesion.begin(), spec.micro_cohesion.end());
  rel.phimu_min = *fmin, rel.phimu_max = *fmax, rel.cmu_min = *cmin, rel.cmu_max = *cmax;
  // The c(c_mu) lines do not pass through the origin (measured intercepts
  // -10 to -33 kPa: bonds of a low strength break before they carry): the
  // inversion uses their mean intercept.
  rel.cohesion_intercept_pa = c0;
  if (spec.cohesion_from_shear())
    f.friction_plane = fit_friction_plane(f.envelope_phi_mu, f.envelope_c_mu, phi_macro);
  return f;
}

json sweep_json(const CalibrationSpec& spec, const SweepResults& sweep, const SweepFits& fits) {
  json shear = json::array(), comp = json::array();
  for (std::size_t e = 0; e < sweep.shear.size(); ++e)
    for (std::size_t k = 0; k < spec.normal_pressures.size(); ++k) {
      const LabCaseResult& r = sweep.shear[e][k];
      shear.push_back({{"micro_friction_deg", sweep.shear_phi_mu[e]},
                       {"micro_cohesion_Pa", sweep.shear_c_mu[e]},
                       {"normal_pressure_Pa", spec.normal_pressures[k]},
                       {"peak_shear_stress_Pa", r.peak},
                       {"normal_stress_at_peak_Pa", r.normal_stress_at_peak},
                       {"residual_shear_stress_Pa", r.residual},
                       {"normal_stress_mean_Pa", r.normal_stress_mean},
                       {"normal_pressure_max_deviation", r.normal_pressure_max_deviation},
                       {"inertial_number", r.inertial_number},
                       {"kinetic_to_elastic_max", r.kinetic_to_elastic_max},
                       {"wall_seconds", r.wall_seconds}});
    }
  for (std::size_t i = 0; i < sweep.compression.size(); ++i)
    for (std::size_t k = 0; k < spec.micro_cohesion.size(); ++k) {
      const LabCaseResult& r = sweep.compression[i][k];
      comp.push_back({{"micro_friction_deg", spec.micro_friction_deg[i]},
                      {"micro_cohesion_Pa", spec.micro_cohesion[k]},
                      {"ucs_Pa", r.peak},
                      {"peak_passed", r.peak_passed},
                      {"strain_at_peak", r.strain_at_peak},
                      {"youngs_modulus_Pa", r.youngs_modulus},
                      {"macro_cohesion_Pa", fits.macro_cohesion[i][k]},
                      {"inertial_number", r.inertial_number},
                      {"kinetic_to_elastic_max", r.kinetic_to_elastic_max},
                      {"wall_seconds", r.wall_seconds}});
    }
  return {{"shear", shear}, {"compression", comp}};
}

json fits_json(const CalibrationSpec& spec, const SweepFits& f) {
  json env = json::array(), clines = json::array();
  for (std::size_t e = 0; e < f.envelopes.size(); ++e) {
    const MohrCoulombFit& mc = f.envelopes[e];
    env.push_back({{"micro_friction_deg", f.envelope_phi_mu[e]},
                   {"micro_cohesion_Pa", f.envelope_c_mu[e]},
                   {"cohesion_Pa", mc.cohesion_pa},
                   {"se_cohesion_Pa", mc.se_cohesion_pa},
                   {"friction_angle_deg", mc.phi_deg},
                   {"se_friction_angle_deg", mc.se_phi_deg},
                   {"r2", mc.r2},
                   {"residuals_Pa", mc.residuals}});
  }
  const std::size_t per = spec.shear_envelopes_per_friction();
  for (std::size_t i = 0; i < spec.micro_friction_deg.size(); ++i) {
    json jl = line_json(f.cohesion_lines[i]);
    jl["micro_friction_deg"] = spec.micro_friction_deg[i];
    if (!spec.cohesion_from_shear()) jl["macro_friction_deg_used"] = f.envelopes[i * per].phi_deg;
    clines.push_back(jl);
  }
  std::vector<double> slopes;
  for (const LinearFit& l : f.cohesion_lines) slopes.push_back(l.slope);
  const QuadraticFit& q = f.relations.slope_of_phimu;
  return {{"envelopes", env},
          {"envelope_points",
           "(normal stress, shear stress) at each peak, both on the halves' overlap area"},
          {"friction_line", line_json(f.relations.phi_of_phimu)},
          {"friction_line_form", "phi [deg] = intercept + slope * phi_mu [deg] (paper eq. 7)"},
          {"friction_plane",
           spec.cohesion_from_shear()
               ? json{{"intercept_deg", f.friction_plane.intercept},
                      {"per_micro_friction", f.friction_plane.per_phi_mu},
                      {"per_micro_cohesion_deg_per_Pa", f.friction_plane.per_c_mu},
                      {"r2", f.friction_plane.r2},
                      {"residuals_deg", f.friction_plane.residuals},
                      {"form", "phi = intercept + a phi_mu + b c_mu, what the direct-shear "
                               "route inverts (a bonded envelope steepens with c_mu)"}}
               : json(nullptr)},
          {"cohesion_lines", clines},
          {"cohesion_lines_form",
           spec.cohesion_from_shear()
               ? "c = intercept + slope * c_mu, c the bonded direct-shear envelope's intercept"
               : "c = intercept + slope * c_mu, c from the UCS by Mohr-Coulomb (UCS of curves "
                 "that passed a peak)"},
          {"compression_cases_without_peak", f.ucs_not_passed},
          {"slope_fit",
           {{"a", q.a},
            {"b", q.b},
            {"se_a", q.se_a},
            {"se_b", q.se_b},
            {"r2", q.r2},
            {"residuals", q.residuals},
            {"slopes", slopes}}},
          {"slope_fit_form", "c / c_mu = a * phi_mu[deg]^2 + b (paper eq. 8)"}};
}

}  // namespace terron
