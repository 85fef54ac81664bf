#include "calibrate/calibrate.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "calibrate/calibration_file.hpp"
#include "calibrate/calibration_report.hpp"
#include "calibrate/fits.hpp"
#include "calibrate/lab_cases.hpp"
#include "core/error.hpp"
#include "io/checked_file.hpp"
#include "io/result_json.hpp"
#include "lab/specimen_cache.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace terron {

namespace {

json line_json(const LinearFit& f) {
  return {{"intercept", f.intercept},
          {"slope", f.slope},
          {"se_intercept", f.se_intercept},
          {"se_slope", f.se_slope},
          {"r2", f.r2},
          {"residuals", f.residuals},
          {"n", f.n}};
}

LabCase shear_case(double phi_mu, double c_mu, double pressure, double E, double ratio,
                   const std::string& stage) {
  return make_lab_case(LabCase::Kind::shear, phi_mu, c_mu, pressure, E, ratio, stage);
}

LabCase compression_case(double phi_mu, double c_mu, double E, double ratio,
                         const std::string& stage) {
  return make_lab_case(LabCase::Kind::compression, phi_mu, c_mu, 0.0, E, ratio, stage);
}

void write_curve(const fs::path& file, const LabCase& c, const LabCaseResult& r) {
  std::ostringstream o;
  if (c.kind == LabCase::Kind::shear) {
    o << "displacement_m,shear_stress_Pa,platen_rise_m\n";
    for (const auto& p : r.curve) o << p[0] << "," << p[1] << "," << p[2] << "\n";
  } else {
    o << "strain,axial_stress_Pa\n";
    for (const auto& p : r.curve) o << p[0] << "," << p[1] << "\n";
  }
  write_file_atomically(file, o.str());
}

struct Achieved {
  MohrCoulombFit envelope;
  double ucs = 0, phi = 0, c = 0, E = 0;
};

}  // namespace

int run_calibration_file(const std::string& path, const CalibrateOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  const CalibrationSpec spec = read_calibration_file(path);
  const json reference = opt.reference.empty() ? json() : read_reference_calibration(opt.reference);
  const OutputFolders folders = check_output_folders(opt.run, spec.name);
  const fs::path out = folders.final_dir, tmp = folders.work_dir;
  const fs::path cache = out.parent_path();
  prepare_work_folder(folders);
  std::error_code ec;
  fs::create_directories(tmp / "curves", ec);
  if (ec) throw Error((tmp / "curves").string() + ": cannot create (" + ec.message() + ")");
  const bool quiet = opt.run.quiet;

  // One specimen per test for the whole sweep, as the paper does; the
  // verification repeats each test on `replicates` specimens (seeds seed + k).
  if (!quiet)
    std::fprintf(stderr, "terron: calibrate %s: making the specimens\n", spec.name.c_str());
  const int reps = spec.verification_replicates, creps = spec.compression_replicates();
  LabCaseSetup setup;
  ReplicateSpecimens specimens;
  make_replicate_specimens(spec.shear_specimen, spec.compression_specimen, reps, creps,
                           (cache / "specimens").string(), opt.jobs, specimens, setup);
  const SpecimenReport& shear_rep = specimens.shear_report;
  const SpecimenReport& comp_rep = specimens.compression_report;
  const bool shear_reused = specimens.shear_reused, comp_reused = specimens.compression_reused;
  setup.shear = spec.shear;
  setup.compression = spec.compression;
  setup.compression.stop_below_fraction_of_peak = 0.5;  // the peak is what the fit needs
  setup.cache_dir = (cache / "cases").string();
  setup.jobs = opt.jobs;
  setup.quiet = quiet;
  const double E0 = spec.shear_specimen.soil.youngs_modulus;
  const double ratio = spec.tensile_to_cohesion;
  std::size_t cases_run = 0, cases_reused = 0;
  json curves = json::array();
  auto run = [&](const std::vector<LabCase>& cases, const std::string& stage) {
    const std::vector<LabCaseResult> r = run_lab_cases(cases, setup);
    for (std::size_t k = 0; k < cases.size(); ++k) {
      (r[k].reused ? cases_reused : cases_run)++;
      const std::string file = "curves/" + stage + "_" + r[k].hash + ".csv";
      write_curve(tmp / file, cases[k], r[k]);
      curves.push_back({{"stage", stage},
                        {"test", cases[k].kind == LabCase::Kind::shear ? "shear" : "compression"},
                        {"micro_friction_deg", cases[k].micro_friction_deg},
                        {"micro_cohesion_Pa", cases[k].micro_cohesion},
                        {"normal_pressure_Pa", cases[k].normal_pressure},
                        {"file", file}});
    }
    return r;
  };

  // ---- 1. Sweep ----
  std::vector<LabCase> sweep;
  for (double f : spec.micro_friction_deg)
    for (double p : spec.normal_pressures)
      sweep.push_back(shear_case(f, spec.shear_micro_cohesion, p, E0, ratio, "sweep"));
  for (double f : spec.micro_friction_deg)
    for (double c : spec.micro_cohesion)
      sweep.push_back(compression_case(f, c, E0, ratio, "sweep"));
  if (!quiet) std::fprintf(stderr, "terron: calibrate: sweep of %zu cases\n", sweep.size());
  const std::vector<LabCaseResult> sr = run(sweep, "sweep");

  // ---- 2. Fits ----
  const std::size_t nf = spec.micro_friction_deg.size(), np = spec.normal_pressures.size(),
                    nc = spec.micro_cohesion.size();
  json j_shear = json::array(), j_comp = json::array(), j_env = json::array(),
       j_clines = json::array();
  std::vector<double> phi_macro(nf), slope_c(nf), intercept_c(nf);
  std::vector<double> E_ratio;
  for (std::size_t i = 0; i < nf; ++i) {
    std::vector<double> peaks(np);
    for (std::size_t k = 0; k < np; ++k) {
      const LabCaseResult& r = sr[i * np + k];
      peaks[k] = r.peak;
      j_shear.push_back({{"micro_friction_deg", spec.micro_friction_deg[i]},
                         {"micro_cohesion_Pa", spec.shear_micro_cohesion},
                         {"normal_pressure_Pa", spec.normal_pressures[k]},
                         {"peak_shear_stress_Pa", r.peak},
                         {"residual_shear_stress_Pa", r.residual},
                         {"normal_stress_mean_Pa", r.normal_stress_mean},
                         {"normal_pressure_max_deviation", r.normal_pressure_max_deviation},
                         {"inertial_number", r.inertial_number},
                         {"kinetic_to_elastic_max", r.kinetic_to_elastic_max},
                         {"wall_seconds", r.wall_seconds}});
    }
    const MohrCoulombFit mc = fit_mohr_coulomb(spec.normal_pressures, peaks);
    phi_macro[i] = mc.phi_deg;
    j_env.push_back({{"micro_friction_deg", spec.micro_friction_deg[i]},
                     {"cohesion_Pa", mc.cohesion_pa},
                     {"se_cohesion_Pa", mc.se_cohesion_pa},
                     {"friction_angle_deg", mc.phi_deg},
                     {"se_friction_angle_deg", mc.se_phi_deg},
                     {"r2", mc.r2},
                     {"residuals_Pa", mc.residuals}});
    std::vector<double> cmacro(nc);
    for (std::size_t k = 0; k < nc; ++k) {
      const LabCaseResult& r = sr[nf * np + i * nc + k];
      cmacro[k] = cohesion_from_ucs(r.peak, mc.phi_deg);
      if (r.youngs_modulus > 0) E_ratio.push_back(r.youngs_modulus / E0);
      j_comp.push_back({{"micro_friction_deg", spec.micro_friction_deg[i]},
                        {"micro_cohesion_Pa", spec.micro_cohesion[k]},
                        {"ucs_Pa", r.peak},
                        {"strain_at_peak", r.strain_at_peak},
                        {"youngs_modulus_Pa", r.youngs_modulus},
                        {"macro_cohesion_Pa", cmacro[k]},
                        {"inertial_number", r.inertial_number},
                        {"kinetic_to_elastic_max", r.kinetic_to_elastic_max},
                        {"wall_seconds", r.wall_seconds}});
    }
    const LinearFit cl = fit_line(spec.micro_cohesion, cmacro);
    slope_c[i] = cl.slope;
    intercept_c[i] = cl.intercept;
    json jl = line_json(cl);
    jl["micro_friction_deg"] = spec.micro_friction_deg[i];
    jl["macro_friction_deg_used"] = mc.phi_deg;
    j_clines.push_back(jl);
  }
  CalibrationRelations rel;
  rel.phi_of_phimu = fit_line(spec.micro_friction_deg, phi_macro);
  rel.slope_of_phimu = fit_slope_vs_friction(spec.micro_friction_deg, slope_c);
  rel.phimu_min = *std::min_element(spec.micro_friction_deg.begin(), spec.micro_friction_deg.end());
  rel.phimu_max = *std::max_element(spec.micro_friction_deg.begin(), spec.micro_friction_deg.end());
  rel.cmu_min = *std::min_element(spec.micro_cohesion.begin(), spec.micro_cohesion.end());
  rel.cmu_max = *std::max_element(spec.micro_cohesion.begin(), spec.micro_cohesion.end());
  const QuadraticFit& q = rel.slope_of_phimu;
  json fits = {
      {"envelopes", j_env},
      {"friction_line", line_json(rel.phi_of_phimu)},
      {"friction_line_form", "phi [deg] = intercept + slope * phi_mu [deg] (paper eq. 7)"},
      {"cohesion_lines", j_clines},
      {"cohesion_lines_form", "c = intercept + slope * c_mu, c from the UCS by Mohr-Coulomb"},
      {"slope_fit",
       {{"a", q.a},
        {"b", q.b},
        {"se_a", q.se_a},
        {"se_b", q.se_b},
        {"r2", q.r2},
        {"residuals", q.residuals},
        {"slopes", slope_c}}},
      {"slope_fit_form", "c / c_mu = a * phi_mu[deg]^2 + b (paper eq. 8)"}};

  // ---- 3. Inversion ----
  Inversion inv;
  try {
    inv =
        invert(rel, spec.target.friction_angle_deg, spec.target.cohesion, spec.allow_extrapolation);
  } catch (const std::exception& e) {
    // The sweep is kept (cases/), so a rerun with a wider grid reuses it;
    // what it gave is left in OUT.incomplete/ to look at.
    json partial = {{"status", "inversion refused"},
                    {"error", e.what()},
                    {"sweep", {{"shear", j_shear}, {"compression", j_comp}}},
                    {"fits", fits}};
    // The refusal is the error to report; a failure to keep what it had
    // (a full disk) is said beside it.
    std::string kept = (tmp / "calibration.json").string();
    try {
      write_result_json(tmp / "calibration.json", partial);
    } catch (const Error& w) {
      kept = std::string("not kept: ") + w.what();
    }
    throw Error(path + ": " + e.what() + "\n  fitted: " + rel.to_string() +
                "\n  the sweep and its fits: " + kept);
  }
  // The c(c_mu) lines do not pass through the origin (measured intercepts
  // -10 to -23 kPa: bonds of a low strength break before they carry), so
  // c_mu = (c - c0) / k with c0 the intercepts' mean and k = eq. 8 at phi_mu.
  double c0 = 0;
  for (double b : intercept_c) c0 += b / double(nf);
  const double k_at = rel.slope_of_phimu.eval(inv.phi_mu_deg);
  const double c_mu_eq8 = inv.c_mu_pa;
  if (k_at > 0 && spec.target.cohesion - c0 > 0) inv.c_mu_pa = (spec.target.cohesion - c0) / k_at;
  if (!quiet)
    std::fprintf(stderr, "terron: calibrate: inverted: phi_mu %.3f deg, c_mu %.0f Pa%s\n",
                 inv.phi_mu_deg, inv.c_mu_pa, inv.extrapolated ? " (extrapolated)" : "");

  // ---- 4. Verification ----
  double E_mean_ratio = 0;
  for (double r : E_ratio) E_mean_ratio += r / double(E_ratio.size());
  double phi_mu = inv.phi_mu_deg, c_mu = inv.c_mu_pa;
  double E = E0;
  if (spec.calibrate_youngs_modulus && E_mean_ratio > 0)
    E = spec.target.youngs_modulus / E_mean_ratio;  // macro E is proportional to contact E
  json j_ver = json::array();
  std::vector<double> pooled_x = spec.micro_friction_deg, pooled_phi = phi_macro, pooled_w(nf, 1.0);
  bool verified = false;
  Achieved got;
  for (int it = 1; it <= spec.max_iterations; ++it) {
    const std::string stage = "verify" + std::to_string(it);
    // Friction is verified as it was calibrated: at the shear sweep's c_mu
    // (bonds of ~1 MPa make a 24 mm box's envelope at 30-90 kPa bond-dominated).
    const double shear_c =
        spec.verify_shear_with_inverted_cohesion ? c_mu : spec.shear_micro_cohesion;
    const std::vector<LabCase> cases = verification_cases(
        phi_mu, shear_c, c_mu, spec.normal_pressures, E, ratio, stage, reps, creps);
    if (!quiet)
      std::fprintf(stderr,
                   "terron: calibrate: verification %d at phi_mu %.3f deg, c_mu %.0f Pa (%d "
                   "specimen%s per shear test, %d per compression test)\n",
                   it, phi_mu, c_mu, reps, reps > 1 ? "s" : "", creps);
    const VerificationResults vr = split_verification(run(cases, stage), np, reps, creps);
    const std::vector<std::vector<double>>& peaks = vr.peaks;
    const std::vector<double>& ucs = vr.ucs;
    const std::vector<double>& moduli = vr.moduli;
    const AchievedProperties ach = achieved_properties(spec.normal_pressures, peaks, ucs);
    got.envelope = ach.envelope;
    got.phi = ach.phi_deg;
    got.ucs = ach.ucs_pa;
    got.c = ach.c_pa;
    got.E = 0;
    std::size_t n_moduli = 0;
    for (double m : moduli)
      if (m > 0) got.E += m, ++n_moduli;
    if (n_moduli) got.E /= double(n_moduli);
    const double dphi = got.phi - spec.target.friction_angle_deg;
    const double dc = got.c / spec.target.cohesion - 1.0;
    const double dE = spec.target.youngs_modulus > 0 && got.E > 0
                          ? got.E / spec.target.youngs_modulus - 1.0
                          : 0.0;
    bool ok =
        std::abs(dphi) <= spec.friction_tolerance_deg && std::abs(dc) <= spec.cohesion_tolerance;
    if (spec.calibrate_youngs_modulus) ok = ok && std::abs(dE) <= spec.youngs_modulus_tolerance;
    j_ver.push_back({{"iteration", it},
                     {"micro_friction_deg", phi_mu},
                     {"micro_cohesion_Pa", c_mu},
                     {"shear_micro_cohesion_Pa", shear_c},
                     {"contact_youngs_modulus_Pa", E},
                     {"replicates", reps},
                     {"compression_replicates", creps},
                     {"peak_shear_stress_Pa", reps == 1 ? json(peaks[0]) : json(peaks)},
                     {"envelope_cohesion_Pa", got.envelope.cohesion_pa},
                     {"friction_angle_deg", got.phi},
                     {"se_friction_angle_deg", ach.se_phi_deg},
                     {"ucs_Pa", got.ucs},
                     {"ucs_replicates_Pa", ucs},
                     {"se_ucs_Pa", ach.se_ucs_pa},
                     {"cohesion_Pa", got.c},
                     {"se_cohesion_Pa", ach.se_c_pa},
                     {"youngs_modulus_Pa", got.E},
                     {"friction_error_deg", dphi},
                     {"cohesion_error", dc},
                     {"youngs_modulus_error", dE},
                     {"within_tolerance", ok}});
    if (!quiet)
      std::fprintf(stderr,
                   "terron: calibrate: got phi %.2f +- %.2f deg (target %.2f), c %.0f +- %.0f Pa "
                   "(target %.0f)%s\n",
                   got.phi, ach.se_phi_deg, spec.target.friction_angle_deg, got.c,
                   std::isfinite(ach.se_c_pa) ? ach.se_c_pa : 0.0, spec.target.cohesion,
                   ok ? ": within tolerance" : "");
    if (ok) {
      verified = true;
      break;
    }
    if (it == spec.max_iterations) break;
    const CalibrationIterate cur{phi_mu, c_mu, got.phi, got.c};
    try {
      const SecantUpdate up =
          secant_correct(rel, cur, spec.target.friction_angle_deg, spec.target.cohesion);
      // phi_mu comes from one line through every envelope so far: the sweep's
      // (one specimen each) and each verification's (weighing its replicates).
      // A run's envelope scatters by ~2 deg around the trend (the same specimen
      // at phi_mu 3.0 and 3.008 deg gave 21.4 and 25.1 deg), so a lone run
      // neither overrules the sweep nor is ignored by it.
      pooled_x.push_back(phi_mu), pooled_phi.push_back(got.phi), pooled_w.push_back(double(reps));
      const LinearFit pooled = fit_weighted_line(pooled_x, pooled_phi, pooled_w);
      const double step_to =
          pooled.slope > 0 ? (spec.target.friction_angle_deg - pooled.intercept) / pooled.slope
                           : up.phi_mu_deg;
      j_ver.back()["friction_line_pooled"] = line_json(pooled);
      // A friction already within tolerance stays where it is: a step would
      // chase the run's noise, and the shear tests (cohesionless) are then
      // the cached ones, so a run that corrects c alone costs only the
      // compression tests.
      if (std::abs(dphi) > spec.friction_tolerance_deg)
        phi_mu = spec.allow_extrapolation ? std::max(step_to, 0.0)
                                          : std::clamp(step_to, rel.phimu_min, rel.phimu_max);
      // c is affine in c_mu, c = c0 + k c_mu, with k from eq. 8 (the sweep's
      // wide c_mu range knows it well) and c0 from every run so far at this
      // phi_mu, weighed by its compression specimens: one run's UCS scatters
      // by 5-10 %, and a Newton step on it alone (c_mu + (c_t - c) / k) sends
      // the next run as far off the other way.
      const double k_new = rel.slope_of_phimu.eval(phi_mu);
      double c0_sum = 0, c0_w = 0;
      for (const auto& r : j_ver)
        if (r["micro_friction_deg"].get<double>() == phi_mu) {
          const double w = r["compression_replicates"].get<double>();
          c0_sum +=
              w * (r["cohesion_Pa"].get<double>() - k_new * r["micro_cohesion_Pa"].get<double>());
          c0_w += w;
        }
      const double c0_here = c0_w > 0 ? c0_sum / c0_w : got.c - k_new * c_mu;
      c_mu = k_new > 0 ? (spec.target.cohesion - c0_here) / k_new : up.c_mu_pa;
      if (!(c_mu > 0)) c_mu = up.c_mu_pa;
    } catch (const std::exception& e) {
      j_ver.back()["correction_refused"] = e.what();
      break;
    }
    if (spec.calibrate_youngs_modulus && got.E > 0) E *= spec.target.youngs_modulus / got.E;
  }
  // The result is the run that came closest (in units of the tolerances):
  // with noisy tests a later run is not always a better one.
  std::size_t best = 0;
  auto miss = [&](const json& r) {
    return std::max(std::abs(r["friction_error_deg"].get<double>()) / spec.friction_tolerance_deg,
                    std::abs(r["cohesion_error"].get<double>()) / spec.cohesion_tolerance);
  };
  for (std::size_t k = 1; k < j_ver.size(); ++k)
    if (miss(j_ver[k]) < miss(j_ver[best])) best = k;
  const json verification_result = j_ver[best];
  // Why a calibration that did not verify could not: either the tests' own
  // noise is as large as the tolerance (then no step can be trusted), or the
  // iterations ran out.
  std::string why_not;
  if (!verified) {
    const json& r = verification_result;
    const double se_phi = r["se_friction_angle_deg"].is_number()
                              ? r["se_friction_angle_deg"].get<double>()
                              : std::numeric_limits<double>::quiet_NaN();
    const double se_c = r["se_cohesion_Pa"].is_number()
                            ? r["se_cohesion_Pa"].get<double>() / spec.target.cohesion
                            : std::numeric_limits<double>::quiet_NaN();
    std::ostringstream os;
    os.precision(3);
    if ((std::isfinite(se_phi) && se_phi > 0.5 * spec.friction_tolerance_deg) ||
        (std::isfinite(se_c) && se_c > 0.5 * spec.cohesion_tolerance))
      os << "the verification tests' own standard error (phi +- " << se_phi << " deg, c +- "
         << 100 * se_c << " %) is more than half the tolerance (" << spec.friction_tolerance_deg
         << " deg, " << 100 * spec.cohesion_tolerance
         << " %): a run at the right parameters misses it often; more specimens per test "
            "([verification] replicates) or larger specimens narrow it";
    else
      os << "no run within tolerance after " << j_ver.size()
         << " iterations ([verification] max_iterations)";
    why_not = os.str();
    if (!quiet) std::fprintf(stderr, "terron: calibrate: not verified: %s\n", why_not.c_str());
  }

  // ---- Results ----
  json j;
  j["program"] = "terron";
  j["calibration"] = spec.name;
  j["file"] = path;
  j["status"] = verified ? "verified" : "not within tolerance";
  if (!verified) j["why_not_verified"] = why_not;
  j["target"] = {{"friction_angle_deg", spec.target.friction_angle_deg},
                 {"cohesion_Pa", spec.target.cohesion},
                 {"youngs_modulus_Pa", spec.target.youngs_modulus}};
  j["tolerance"] = {{"friction_deg", spec.friction_tolerance_deg},
                    {"cohesion_fraction", spec.cohesion_tolerance},
                    {"youngs_modulus_fraction", spec.youngs_modulus_tolerance}};
  j["specimens"] = {{"shear",
                     {{"particles", shear_rep.particles},
                      {"porosity", shear_rep.porosity},
                      {"coordination", shear_rep.coordination},
                      {"reused", shear_reused},
                      {"diameter_m", spec.shear_specimen.diameter},
                      {"height_m", spec.shear_specimen.height}}},
                    {"compression",
                     {{"particles", comp_rep.particles},
                      {"porosity", comp_rep.porosity},
                      {"coordination", comp_rep.coordination},
                      {"reused", comp_reused},
                      {"diameter_m", spec.compression_specimen.diameter},
                      {"height_m", spec.compression_specimen.height}}}};
  j["settings"] = {{"shear_velocity_m_s", spec.shear.shear_velocity},
                   {"shear_distance_m", spec.shear.shear_distance},
                   {"peak_window_m", spec.shear.peak_window},
                   {"platen_velocity_m_s", spec.compression.platen_velocity},
                   {"shear_micro_cohesion_Pa", spec.shear_micro_cohesion},
                   {"tensile_to_cohesion", spec.tensile_to_cohesion},
                   {"bond_distance_factor", spec.shear_specimen.model.bond_distance_factor},
                   {"bond_starts_unloaded", spec.shear_specimen.model.bond_starts_unloaded},
                   {"loading", "rigid platens"}};
  j["sweep"] = {{"shear", j_shear}, {"compression", j_comp}};
  j["fits"] = fits;
  j["inversion"] = {
      {"micro_friction_deg", inv.phi_mu_deg},
      {"micro_cohesion_Pa", inv.c_mu_pa},
      {"micro_cohesion_through_origin_Pa", c_mu_eq8},
      {"cohesion_intercept_mean_Pa", c0},
      {"rule", "phi_mu from eq. 7; c_mu = (c - c0) / (a phi_mu^2 + b)"},
      // How well the sweep's line knows phi at the inverted phi_mu.
      {"friction_line_se_at_inversion_deg",
       prediction_se(rel.phi_of_phimu, spec.micro_friction_deg, inv.phi_mu_deg)},
      {"iteration_rule",
       "phi_mu from one line through the sweep's envelopes (weight 1) and each "
       "verification's (weight: its replicates), kept once within tolerance; c_mu from eq. 8's "
       "slope and the mean offset c - k c_mu of the runs at that phi_mu"},
      {"extrapolated", inv.extrapolated}};
  j["verification"] = j_ver;
  j["result"] = verification_result;
  j["result"]["chosen_as"] =
      "the verification run closest to the targets, in units of the tolerances";
  j["youngs_modulus_check"] = {
      {"contact_youngs_modulus_Pa", E0},
      {"macro_to_contact_ratio_mean", E_mean_ratio},
      {"ratios", E_ratio},
      {"note",
       "initial modulus of the compression tests (10-50 % of the peak) over the contacts' E"}};
  Material soil = spec.shear_specimen.soil;
  soil.name = "soil_" + spec.name;
  soil.friction_angle_deg = verification_result["micro_friction_deg"];
  soil.cohesion = verification_result["micro_cohesion_Pa"];
  soil.tensile_strength = ratio * soil.cohesion;
  soil.youngs_modulus = verification_result["contact_youngs_modulus_Pa"];
  j["soil"] = {{"name", soil.name},
               {"density", soil.density},
               {"youngs_modulus", soil.youngs_modulus},
               {"poisson_ratio", soil.poisson_ratio},
               {"friction_angle_deg", soil.friction_angle_deg},
               {"cohesion", soil.cohesion},
               {"tensile_strength", soil.tensile_strength},
               {"damping_normal", soil.damping_normal},
               {"damping_tangential", soil.damping_tangential},
               {"radius_min", spec.shear_specimen.radius_min},
               {"radius_max", spec.shear_specimen.radius_max},
               {"macro_friction_angle_deg", spec.target.friction_angle_deg},
               {"macro_cohesion_Pa", spec.target.cohesion},
               {"bulk_density", spec.target.bulk_density},
               {"adhesion", spec.target.adhesion},
               {"soil_metal_friction_deg", spec.target.soil_metal_friction_deg},
               {"bond_distance_factor", spec.shear_specimen.model.bond_distance_factor}};
  j["curves"] = curves;
  j["cases_run"] = cases_run;
  j["cases_reused"] = cases_reused;
  j["wall_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const fs::path result_file = tmp / "calibration.json";
  j = checked_result_json(j, result_file.string());
  if (!opt.reference.empty()) j["reference"] = compare_calibrations(j, reference, opt.reference);
  write_result_json(result_file, j);
  write_soil_toml(tmp / "soil.toml", j);
  write_calibration_report(tmp, j, opt.run.make_figures);
  publish_output(folders);
  if (!quiet)
    std::fprintf(stderr, "terron: calibrate: %s; %zu cases run, %zu reused; results in %s\n",
                 verified ? "verified" : "NOT within tolerance", cases_run, cases_reused,
                 out.string().c_str());
  return verified ? 0 : 3;
}

}  // namespace terron
