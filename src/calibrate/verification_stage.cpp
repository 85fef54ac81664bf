#include "calibrate/verification_stage.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "io/result_json.hpp"

using nlohmann::json;

namespace terron {

InversionStage invert_for_target(const CalibrationSpec& spec, const SweepFits& fits) {
  const CalibrationRelations& rel = fits.relations;
  InversionStage s;
  if (fits.bond_route) {
    s.shear_route = true;
    s.closest = invert_closest_bond(fits.bond, spec.target.friction_angle_deg, spec.target.cohesion,
                                    spec.friction_tolerance_deg, spec.cohesion_tolerance_abs(),
                                    spec.allow_extrapolation);
    s.inversion = s.closest.inversion;
    return s;
  }
  if (spec.cohesion_from_shear()) {
    s.shear_route = true;
    s.closest = invert_closest(fits.friction_plane, rel, spec.target.friction_angle_deg,
                               spec.target.cohesion, spec.friction_tolerance_deg,
                               spec.cohesion_tolerance_abs(), spec.allow_extrapolation);
    s.inversion = s.closest.inversion;
    s.inversion.t_pa = spec.tied_tensile(s.inversion.c_mu_pa);
    s.c_mu_through_origin = spec.target.cohesion / rel.slope_of_phimu.eval(s.inversion.phi_mu_deg);
    return s;
  }
  s.inversion = invert(rel, spec.target.friction_angle_deg, spec.target.cohesion,
                       spec.allow_extrapolation);
  s.inversion.t_pa = spec.tied_tensile(s.inversion.c_mu_pa);
  const double k = rel.slope_of_phimu.eval(s.inversion.phi_mu_deg);
  s.c_mu_through_origin = spec.cohesionless() ? 0.0 : spec.target.cohesion / k;
  s.friction_line_se_at_phi_mu =
      prediction_se(rel.phi_of_phimu, spec.micro_friction_deg, s.inversion.phi_mu_deg);
  return s;
}

std::vector<IntervalCheck> envelope_checks(const CalibrationSpec& spec, const MohrCoulombFit& e,
                                           bool with_cohesion) {
  const double dof = double(e.n) - 2.0, c_t = spec.target.cohesion;
  std::vector<IntervalCheck> checks = {
      {e.phi_deg, e.se_phi_deg, dof, spec.target.friction_angle_deg, spec.friction_tolerance_deg}};
  if (with_cohesion)
    checks.push_back({e.cohesion_pa, e.se_cohesion_pa, dof, c_t, spec.cohesion_tolerance_abs()});
  return checks;
}

namespace {

bool outside(double v, double lo, double hi) {
  const double tol = 1e-9 * std::max(std::abs(lo), std::abs(hi));
  return v < lo - tol || v > hi + tol;
}

// On the direct-shear route c is the bonded envelope's intercept; the UCS's
// Mohr-Coulomb c stays in the record beside it. A cohesionless soil has no
// UCS: its c is its unbonded envelope's intercept.
void use_envelope_cohesion(VerificationRun& v, bool cohesionless) {
  AchievedProperties& a = v.achieved;
  if (cohesionless) {
    v.notes["cohesion_source"] = "the unbonded direct-shear envelope's intercept (no UCS)";
    return;  // achieved_shear_properties set c from the envelope
  }
  v.notes["cohesion_source"] = "the bonded direct-shear envelope's intercept";
  put_or_undefined(v.notes, "cohesion_from_ucs_Pa", a.c_pa, kNoMohrCircle);
  a.c_pa = a.envelope.cohesion_pa;
  a.se_c_pa = a.envelope.se_cohesion_pa;
}

// Whether a run's intervals have decided it against the target: both within
// their tolerances, or one wholly outside (what more specimens would not
// change). c counts on the direct-shear route only: on the compression route
// it comes from the UCS, whose specimens do not grow.
bool run_decided(const CalibrationSpec& spec, const AchievedProperties& a) {
  return decide(envelope_checks(spec, a.envelope, spec.cohesion_from_shear())) !=
         Decision::undecided;
}

// A run's UCS and E from its compression replicates (those that passed a peak).
void take_compression(const CalibrationSpec& spec, int it, const VerificationResults& vr,
                      VerificationRun& v) {
  v.moduli = vr.moduli;
  std::size_t n_moduli = 0;
  for (std::size_t k = 0; k < vr.ucs.size(); ++k) {
    if (!vr.ucs_passed[k]) {  // a curve still rising at its end has no strength
      ++v.ucs_not_passed;
      continue;
    }
    v.ucs.push_back(vr.ucs[k]);
    if (vr.moduli[k] > 0) v.E += vr.moduli[k], ++n_moduli;
  }
  if (v.ucs.empty())
    throw Error(spec.path + ": verification " + std::to_string(it) +
                ": no compression replicate passed a peak by [unconfined_compression] max_strain");
  if (n_moduli) v.E /= double(n_moduli);
}

// One verification run at (phi_mu, c_mu): the tuned tests and what they gave.
// Sequential: shear specimens a batch at a time (the first with the
// compression tests) until run_decided or the most the file allows.
VerificationRun verification_run(const CalibrationSpec& spec, CaseRunner& runner, int it,
                                 double phi_mu, BondStrength bond, double E, bool quiet) {
  const int batch = spec.verification_replicates, most = spec.verification_replicates_max(),
            creps = spec.compression_replicates();
  const double c_mu = bond.c_mu;
  VerificationRun v;
  v.iteration = it, v.phi_mu = phi_mu, v.c_mu = c_mu, v.t = bond.t, v.contact_E = E;
  // Friction is verified as it was calibrated: at the shear sweep's c_mu
  // (bonds of ~1 MPa make a 24 mm box's envelope at 30-90 kPa bond-dominated);
  // the delivered, bonded soil is sheared afterwards (check_delivered_soil).
  const bool inverted = spec.verify_shear_with_inverted_cohesion;
  v.shear_c_mu = inverted ? c_mu : spec.shear_micro_cohesion;
  v.shear_t = inverted ? bond.t : spec.tied_tensile(spec.shear_micro_cohesion);
  const std::string stage = "verify" + std::to_string(it);
  for (int have = 0; have < most;) {
    const int more = std::min(batch, most - have), comp = have == 0 ? creps : 0;
    if (!quiet)
      std::fprintf(stderr,
                   "terron: calibrate: verification %d at phi_mu %.3f deg, c_mu %.0f Pa, t %.0f "
                   "Pa (%d specimen%s per shear test, %d before; %d per compression test)\n",
                   it, phi_mu, c_mu, bond.t, more, more > 1 ? "s" : "", have, comp);
    std::vector<LabCase> cases = verification_cases(phi_mu, {v.shear_c_mu, v.shear_t}, bond,
                                                    spec.normal_pressures, E, stage, more, comp);
    for (LabCase& c : cases)
      if (c.kind == LabCase::Kind::shear) c.replicate += have;
    const VerificationResults vr =
        split_verification(runner.run(cases, stage), spec.normal_pressures.size(), more, comp);
    v.peaks.insert(v.peaks.end(), vr.peaks.begin(), vr.peaks.end());
    v.sigma.insert(v.sigma.end(), vr.sigma.begin(), vr.sigma.end());
    if (have == 0 && !spec.cohesionless()) take_compression(spec, it, vr, v);
    have += more;
    ++v.batches;
    v.achieved = spec.cohesionless() ? achieved_shear_properties(v.sigma, v.peaks)
                                     : achieved_properties(v.sigma, v.peaks, v.ucs);
    if (spec.cohesion_from_shear() || spec.cohesionless())
      use_envelope_cohesion(v, spec.cohesionless());
    if (run_decided(spec, v.achieved)) break;
  }
  const CalibrationTarget& t = spec.target;
  v.friction_error_deg = v.achieved.phi_deg - t.friction_angle_deg;
  // A fraction of the target's c; undefined (NaN, written as null) for a target of 0.
  v.cohesion_error = spec.cohesionless() ? std::numeric_limits<double>::quiet_NaN()
                                         : v.achieved.c_pa / t.cohesion - 1.0;
  v.youngs_modulus_error = t.youngs_modulus > 0 && v.E > 0 ? v.E / t.youngs_modulus - 1.0 : 0.0;
  v.within_tolerance = std::abs(v.friction_error_deg) <= spec.friction_tolerance_deg &&
                       std::abs(spec.cohesion_miss(v.achieved.c_pa)) <= 1.0;
  if (spec.calibrate_youngs_modulus)
    v.within_tolerance =
        v.within_tolerance && std::abs(v.youngs_modulus_error) <= spec.youngs_modulus_tolerance;
  // The delivered check asks for its 90 % intervals within the tolerances, so
  // a soil handed on at the tolerance's edge is undecided however many
  // specimens it gets; on 36 specimens of the 24 mm box the interval is +-0.8
  // deg (the compacted clay) to +-2.3 deg (Table 1), so the soil must be well
  // inside (BENCHMARKS.md, "Grids from the target").
  // Each property: its estimate within half its tolerance, or within its own
  // standard error (a correction cannot tell a smaller miss from the run's
  // noise: on the compacted clay a step from a run 0.03 deg and 7.7 % off went
  // to one 1.6 deg and 21 % off, at nearly the same micro parameters), or its
  // interval within the whole tolerance.
  const std::vector<IntervalCheck> checks =
      envelope_checks(spec, v.achieved.envelope, spec.cohesion_from_shear());
  auto settled = [](const IntervalCheck& ch) {
    const double se = std::isfinite(ch.se) ? ch.se : 0.0;
    return std::abs(ch.value - ch.target) <= std::max(0.5 * ch.tolerance, se) ||
           decide({ch}) == Decision::within;
  };
  const double se_c = std::isfinite(v.achieved.se_c_pa) ? v.achieved.se_c_pa : 0.0;
  const bool c_settled = checks.size() > 1
                             ? settled(checks[1])
                             : std::abs(v.achieved.c_pa - t.cohesion) <=
                                   std::max(0.5 * spec.cohesion_tolerance_abs(), se_c);
  v.centred = v.within_tolerance && settled(checks[0]) && c_settled;
  if (!quiet)
    std::fprintf(stderr,
                 "terron: calibrate: got phi %.2f +- %.2f deg (target %.2f), c %.0f +- %.0f Pa "
                 "(target %.0f) on %zu specimens%s\n",
                 v.achieved.phi_deg, v.achieved.se_phi_deg, t.friction_angle_deg, v.achieved.c_pa,
                 std::isfinite(v.achieved.se_c_pa) ? v.achieved.se_c_pa : 0.0, t.cohesion,
                 v.peaks.size(),
                 v.centred            ? ": centred (each miss within half its tolerance or its standard error)"
                 : v.within_tolerance ? ": within tolerance, not centred"
                                      : "");
  return v;
}

struct NextParameters {
  double phi_mu, c_mu, t;
};

// The bond route's correction: the planes refitted through the sweep's
// envelopes (one specimen each, weight 1) and every verification run so far
// (weight: its specimens), and their closest point to the target. A constant
// offset, as on the tied shear route, keeps the sweep's slopes; one specimen
// per grid point knows them poorly (the Table 1 sweep put phi 20.3 deg at
// c_mu 0.40 MPa where twelve specimens measured 27.2), and the runs, each on
// many specimens at its own point, measure them where the answer lies.
NextParameters next_on_bond_route(const CalibrationSpec& spec, const SweepFits& fits,
                                  std::vector<VerificationRun>& runs) {
  std::vector<MicroPoint> points;
  std::vector<double> phi, c, w;
  for (std::size_t e = 0; e < fits.envelopes.size(); ++e) {
    points.push_back({fits.envelope_phi_mu[e], fits.envelope_c_mu[e], fits.envelope_t[e]});
    phi.push_back(fits.envelopes[e].phi_deg), c.push_back(fits.envelopes[e].cohesion_pa);
    w.push_back(1.0);
  }
  for (const VerificationRun& r : runs) {
    points.push_back({r.phi_mu, r.c_mu, r.t});
    phi.push_back(r.achieved.phi_deg), c.push_back(r.achieved.c_pa);
    w.push_back(double(r.peaks.size()));
  }
  BondRelations pooled = fit_bond_relations(points, phi, c, w);
  pooled.box = fits.bond.box;  // the runs lie inside the swept box; the search stays in it
  const ClosestInversion next = invert_closest_bond(
      pooled, spec.target.friction_angle_deg, spec.target.cohesion, spec.friction_tolerance_deg,
      spec.cohesion_tolerance_abs(), spec.allow_extrapolation);
  runs.back().notes["correction"] = {{"planes_pooled", bond_planes_json(pooled)},
                                     {"next_phi_predicted_deg", next.phi_predicted_deg},
                                     {"next_c_predicted_Pa", next.c_predicted_pa},
                                     {"reachable", next.reachable},
                                     {"note", next.note}};
  return {next.inversion.phi_mu_deg, next.inversion.c_mu_pa, next.inversion.t_pa};
}

// The direct-shear route's correction: the relations shifted by the runs'
// mean residuals against them (each run weighed by its specimens: its
// estimate's noise falls as 1/sqrt of them), and the closest point to the
// target of the shifted relations.
NextParameters next_on_shear_route(const CalibrationSpec& spec, const SweepFits& fits,
                                   std::vector<VerificationRun>& runs) {
  double dphi = 0, dc = 0, w = 0;
  for (const VerificationRun& r : runs) {
    const double n = double(r.peaks.size());
    dphi += n * (r.achieved.phi_deg - fits.friction_plane.eval(r.phi_mu, r.c_mu));
    dc += n * (r.achieved.c_pa - cohesion_of(fits.relations, r.phi_mu, r.c_mu));
    w += n;
  }
  dphi /= w, dc /= w;
  const ClosestInversion c =
      invert_closest(fits.friction_plane, fits.relations, spec.target.friction_angle_deg,
                     spec.target.cohesion, spec.friction_tolerance_deg,
                     spec.cohesion_tolerance_abs(), spec.allow_extrapolation, dphi, dc);
  VerificationRun& cur = runs.back();
  cur.notes["correction"] = {{"friction_offset_deg", dphi},
                             {"cohesion_offset_Pa", dc},
                             {"next_phi_predicted_deg", c.phi_predicted_deg},
                             {"next_c_predicted_Pa", c.c_predicted_pa},
                             {"reachable", c.reachable},
                             {"note", c.note}};
  return {c.inversion.phi_mu_deg, c.inversion.c_mu_pa, spec.tied_tensile(c.inversion.c_mu_pa)};
}

// The correction after a run that missed. phi_mu comes from one line through
// every envelope so far: the sweep's (one specimen each) and each
// verification's (weighing its replicates). A run's envelope scatters by ~2
// deg around the trend, so a lone run neither overrules the sweep nor is
// ignored by it. c is affine in c_mu, c = c0 + k c_mu, with k from eq. 8 (the
// sweep's wide c_mu range knows it well) and c0 from every run so far at this
// phi_mu, weighed by its compression specimens: a Newton step on one run's
// UCS alone (scattering by 5-10 %) sends the next run as far off the other
// way. Both stay inside the swept ranges unless extrapolation is allowed.
// phi_mu on the tied and cohesionless routes: from the one line through every
// envelope so far (see next_parameters), kept where the friction is already
// within tolerance (a step would chase the run's noise, and a run that
// corrects c alone reuses the shear tests); `fallback` where the pooled line
// does not rise.
double next_micro_friction(const CalibrationSpec& spec, const SweepFits& fits,
                           std::vector<VerificationRun>& runs, double fallback) {
  const CalibrationRelations& rel = fits.relations;
  VerificationRun& cur = runs.back();
  std::vector<double> x = fits.envelope_phi_mu, phi, w(x.size(), 1.0);
  for (const MohrCoulombFit& e : fits.envelopes) phi.push_back(e.phi_deg);
  for (const VerificationRun& r : runs)
    x.push_back(r.phi_mu), phi.push_back(r.achieved.phi_deg), w.push_back(double(r.peaks.size()));
  const LinearFit pooled = fit_weighted_line(x, phi, w);
  cur.notes["friction_line_pooled"] = line_json(pooled);
  if (std::abs(cur.friction_error_deg) <= spec.friction_tolerance_deg) return cur.phi_mu;
  const double to = pooled.slope > 0
                        ? (spec.target.friction_angle_deg - pooled.intercept) / pooled.slope
                        : fallback;
  return spec.allow_extrapolation ? std::max(to, 0.0)
                                  : std::clamp(to, rel.phimu_min, rel.phimu_max);
}

NextParameters next_parameters(const CalibrationSpec& spec, const SweepFits& fits,
                               std::vector<VerificationRun>& runs) {
  if (fits.bond_route) return next_on_bond_route(spec, fits, runs);
  if (spec.cohesion_from_shear()) return next_on_shear_route(spec, fits, runs);
  VerificationRun& cur = runs.back();
  if (spec.cohesionless())  // no c_mu to correct; a flat pooled line keeps phi_mu
    return {next_micro_friction(spec, fits, runs, cur.phi_mu), 0.0, 0.0};
  const CalibrationRelations& rel = fits.relations;
  const double target_phi = spec.target.friction_angle_deg, target_c = spec.target.cohesion;
  const SecantUpdate up = secant_correct(
      rel, {cur.phi_mu, cur.c_mu, cur.achieved.phi_deg, cur.achieved.c_pa}, target_phi, target_c);
  NextParameters n{cur.phi_mu, cur.c_mu, cur.t};
  n.phi_mu = next_micro_friction(spec, fits, runs, up.phi_mu_deg);
  const double k = rel.slope_of_phimu.eval(n.phi_mu);
  double c0_sum = 0, c0_w = 0;
  for (const VerificationRun& r : runs)
    if (r.phi_mu == n.phi_mu) {
      const double wt = double(r.ucs.size());
      c0_sum += wt * (r.achieved.c_pa - k * r.c_mu);
      c0_w += wt;
    }
  const double c0 = c0_w > 0 ? c0_sum / c0_w : cur.achieved.c_pa - k * cur.c_mu;
  n.c_mu = k > 0 ? (target_c - c0) / k : up.c_mu_pa;
  if (!(n.c_mu > 0)) n.c_mu = up.c_mu_pa;
  if (!spec.allow_extrapolation) n.c_mu = std::clamp(n.c_mu, rel.cmu_min, rel.cmu_max);
  n.t = spec.tied_tensile(n.c_mu);
  return n;
}

}  // namespace

std::vector<VerificationRun> run_verification(const CalibrationSpec& spec, CaseRunner& runner,
                                              const SweepFits& fits, const InversionStage& inv,
                                              const ModulusStage& modulus, bool quiet) {
  const CalibrationRelations& rel = fits.relations;
  double phi_mu = inv.inversion.phi_mu_deg, c_mu = inv.inversion.c_mu_pa, t = inv.inversion.t_pa;
  double E = modulus.contact_E;
  std::vector<VerificationRun> runs;
  for (int it = 1; it <= spec.max_iterations; ++it) {
    runs.push_back(verification_run(spec, runner, it, phi_mu, {c_mu, t}, E, quiet));
    VerificationRun& r = runs.back();
    r.extrapolated = fits.bond_route ? !fits.bond.box.contains({phi_mu, c_mu, t})
                                     : outside(phi_mu, rel.phimu_min, rel.phimu_max) ||
                                           outside(c_mu, rel.cmu_min, rel.cmu_max);
    if (r.centred || it == spec.max_iterations) break;
    if (!std::isfinite(r.achieved.c_pa)) {  // a falling envelope: no correction to take
      r.notes["stopped"] =
          "the envelope's phi is outside [0, 90) deg: c and its correction "
          "are undefined (more or larger specimens)";
      break;
    }
    try {
      const NextParameters n = next_parameters(spec, fits, runs);
      if (n.phi_mu == phi_mu && n.c_mu == c_mu && n.t == t) {  // a rerun would repeat the cases
        runs.back().notes["stopped"] = "the correction gives the same micro parameters";
        break;
      }
      phi_mu = n.phi_mu, c_mu = n.c_mu, t = n.t;
    } catch (const std::exception& e) {
      runs.back().notes["correction_refused"] = e.what();
      break;
    }
    // The delivered bonds' macro E, moved along the stage's measured power law
    // where it left the tolerance.
    if (spec.calibrate_youngs_modulus && r.E > 0 &&
        std::abs(r.E / spec.target.youngs_modulus - 1.0) > spec.youngs_modulus_tolerance)
      E *= std::pow(spec.target.youngs_modulus / r.E, 1.0 / modulus.exponent);
  }
  return runs;
}

std::size_t closest_run(const CalibrationSpec& spec, const std::vector<VerificationRun>& runs) {
  auto miss = [&](const VerificationRun& r) {
    const double m = std::max(std::abs(r.friction_error_deg) / spec.friction_tolerance_deg,
                              std::abs(spec.cohesion_miss(r.achieved.c_pa)));
    return std::isfinite(m) ? m : INFINITY;  // an undefined c is the furthest miss
  };
  std::size_t best = 0;
  for (std::size_t k = 1; k < runs.size(); ++k)
    if (miss(runs[k]) < miss(runs[best])) best = k;
  return best;
}

json verification_json(const VerificationRun& r) {
  const AchievedProperties& a = r.achieved;
  json j = {{"iteration", r.iteration},
            {"micro_friction_deg", r.phi_mu},
            {"micro_cohesion_Pa", r.c_mu},
            {"shear_micro_cohesion_Pa", r.shear_c_mu},
            {"tensile_strength_Pa", r.t},
            {"shear_tensile_strength_Pa", r.shear_t},
            {"contact_youngs_modulus_Pa", r.contact_E},
            {"extrapolated", r.extrapolated},
            {"replicates", r.peaks.size()},
            {"looks", r.batches},
            {"compression_replicates", r.ucs.size()},
            {"compression_replicates_without_peak", r.ucs_not_passed},
            {"peak_shear_stress_Pa", r.peaks.size() == 1 ? json(r.peaks[0]) : json(r.peaks)},
            {"normal_stress_at_peak_Pa", r.sigma.size() == 1 ? json(r.sigma[0]) : json(r.sigma)},
            {"envelope_cohesion_Pa", a.envelope.cohesion_pa},
            {"friction_angle_deg", a.phi_deg},
            {"se_friction_angle_deg", a.se_phi_deg},
            {"ucs_replicates_Pa", r.ucs},
            {"youngs_modulus_Pa", r.E},
            {"friction_error_deg", r.friction_error_deg},
            {"youngs_modulus_error", r.youngs_modulus_error},
            {"within_tolerance", r.within_tolerance},
            {"centred", r.centred}};
  const std::string no_ucs = kNoCompressionTest;
  put_or_undefined(j, "ucs_Pa", a.ucs_pa, no_ucs);
  if (r.ucs.empty())
    put_or_undefined(j, "se_ucs_Pa", a.se_ucs_pa, no_ucs);
  else
    j["se_ucs_Pa"] = a.se_ucs_pa;  // NaN for one replicate: written as undefined, with the reason
  put_or_undefined(j, "cohesion_error", r.cohesion_error,
                   "a fraction of a target c of 0; the miss in Pa is cohesion_Pa");
  put_or_undefined(j, "cohesion_Pa", a.c_pa, kNoMohrCircle);
  put_or_undefined(j, "se_cohesion_Pa", a.se_c_pa, kNoMohrCircle);
  if (r.ucs.empty())  // no compression test, so no modulus measured (not one of 0 Pa)
    for (const char* k : {"youngs_modulus_Pa", "youngs_modulus_error"})
      put_or_undefined(j, k, NAN, no_ucs);
  j.update(r.notes);
  return j;
}

}  // namespace terron
