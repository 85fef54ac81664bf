#include "calibrate/calibration_result.hpp"

#include <cmath>

#include "calibrate/shear_box_rule.hpp"
#include "io/material_io.hpp"
#include "io/result_json.hpp"

using nlohmann::json;

namespace terron {

namespace {

json specimens_json(const CalibrationSpec& spec, const ReplicateSpecimens& s) {
  auto one = [](const SpecimenReport& r, bool reused, const SpecimenSpec& sp) {
    // The specimen's dry unit mass, beside the target's bulk density: the same
    // bonds make a much weaker soil in a looser packing (BENCHMARKS.md).
    return json{{"particles", r.particles},  {"porosity", r.porosity},
                {"bulk_density", sp.soil.density * (1.0 - r.porosity)},
                {"deposition_friction_deg", deposition_friction_deg(sp)},
                {"coordination", r.coordination}, {"reused", reused},
                {"diameter_m", sp.diameter}, {"height_m", sp.height}};
  };
  return {{"target_bulk_density", spec.target.bulk_density},
          {"shear", one(s.shear_report, s.shear_reused, spec.shear_specimen)},
          {"compression", spec.cohesionless() ? json(nullptr)
                                              : one(s.compression_report, s.compression_reused,
                                                    spec.compression_specimen)}};
}

// The shear box in largest grains, against ASTM D3080's rule (calibrate/shear_box_rule.hpp).
json shear_box_json(const SpecimenSpec& s) {
  const ShearBoxGrains g = shear_box_grains(s.diameter, s.height, s.radius_max);
  const std::string note = shear_box_size_note(s.diameter, s.height, s.radius_max);
  return {{"diameter_m", s.diameter},
          {"height_m", s.height},
          {"largest_grains_across", g.across},
          {"largest_grains_high", g.high},
          {"astm_d3080_asks", {{"across", kAstmGrainsAcross}, {"high", kAstmGrainsHigh}}},
          {"below_astm_d3080", note.empty() ? json(nullptr) : json(note)}};
}

json settings_json(const CalibrationSpec& spec) {
  return {{"shear_velocity_m_s", spec.shear.shear_velocity},
          {"shear_distance_m", spec.shear.shear_distance},
          {"peak_window_m", spec.shear.peak_window},
          {"platen_velocity_m_s", spec.compression.platen_velocity},
          {"final_strain", spec.compression.final_strain},
          {"peak_drop", spec.compression.peak_drop},
          {"failure_broken_bonds", spec.compression.failure_broken_bonds},
          {"cohesion_from", spec.cohesionless()          ? "none (a cohesionless target)"
                            : spec.cohesion_from_shear() ? "direct_shear"
                                                         : "compression"},
          {"shear_micro_cohesion_Pa", spec.shear_micro_cohesion},
          {"micro_friction_grid", spec.micro_friction_from_target
                                      ? friction_grid_rule_text(spec.cohesionless())
                                      : "the file's"},
          {"bond_grids", spec.bond_grids_from_target ? bond_grid_rule_text()
                         : spec.cohesionless()       ? "none (a cohesionless target)"
                                                     : "the file's"},
          {"tensile_to_cohesion",
           spec.tensile_swept() ? json(nullptr) : json(spec.tensile_to_cohesion)},
          {"tensile_strength_swept_Pa", spec.tensile_strengths},
          {"bond_distance_factor", spec.shear_specimen.model.bond_distance_factor},
          {"bond_starts_unloaded", spec.shear_specimen.model.bond_starts_unloaded},
          {"lab_case_model_version",
           {{"shear", lab_case_model_version(LabCase::Kind::shear)},
            {"compression", lab_case_model_version(LabCase::Kind::compression)}}},
          {"loading", "rigid platens"},
          {"shear_box", shear_box_json(spec.shear_specimen)}};
}

json inversion_json(const CalibrationStages& s) {
  const Inversion& inv = s.inversion.inversion;
  json j = {{"micro_friction_deg", inv.phi_mu_deg},
            {"micro_cohesion_Pa", inv.c_mu_pa},
            {"tensile_strength_Pa", inv.t_pa},
            {"micro_cohesion_through_origin_Pa", s.inversion.c_mu_through_origin},
            {"cohesion_intercept_mean_Pa", s.fits.relations.cohesion_intercept_pa},
            {"rule", "phi_mu from eq. 7; c_mu = (c - c0) / (a phi_mu^2 + b), range-checked"},
            {"friction_line_se_at_inversion_deg", s.inversion.friction_line_se_at_phi_mu},
            {"iteration_rule",
             "phi_mu from one line through the sweep's envelopes (weight 1) and each "
             "verification's (weight: its replicates), kept once within tolerance; c_mu from eq. "
             "8's slope and the mean offset c - k c_mu of the runs at that phi_mu; both clamped "
             "to the swept ranges unless allow_extrapolation"},
            {"extrapolated", inv.extrapolated}};
  if (s.spec.cohesionless()) {
    j["rule"] = "cohesionless target: phi_mu from eq. 7, range-checked; no bonds (c_mu = t = 0)";
    j["iteration_rule"] =
        "phi_mu from one line through the sweep's envelopes (weight 1) and each verification's "
        "(weight: its replicates), kept once within tolerance; clamped to the swept range unless "
        "allow_extrapolation";
    j.erase("micro_cohesion_through_origin_Pa");
    j.erase("cohesion_intercept_mean_Pa");
  }
  if (s.inversion.shear_route) {
    const ClosestInversion& c = s.inversion.closest;
    j["rule"] =
        "direct-shear route: the point of the swept box closest to the target in units of the "
        "tolerances, on phi = plane(phi_mu, c_mu) and c = c0 + (a phi_mu^2 + b) c_mu";
    j["iteration_rule"] =
        "the same search on the relations shifted by the verification runs' mean residuals";
    if (s.fits.bond_route) {
      j["rule"] =
          "bond route: the point of the swept (phi_mu, c_mu, t) box closest to the target in "
          "units of the tolerances, on the phi and c planes (fits.bond_planes); of a line of "
          "such points, the one nearest the box's centre";
      j["iteration_rule"] =
          "the same search on the planes refitted through the sweep's envelopes (weight 1) and "
          "every verification run so far (weight: its specimens)";
      j.erase("micro_cohesion_through_origin_Pa");
      j.erase("cohesion_intercept_mean_Pa");
      j.erase("friction_line_se_at_inversion_deg");
    }
    j["phi_predicted_deg"] = c.phi_predicted_deg;
    j["c_predicted_Pa"] = c.c_predicted_pa;
    j["miss_in_tolerances"] = c.miss_in_tolerances;
    j["target_reachable"] = c.reachable;
    if (!c.reachable) j["not_reachable"] = c.note;
  }
  return j;
}

}  // namespace

json delivered_soil_record(const CalibrationStages& s, const std::string& status) {
  const CalibrationSpec& spec = s.spec;
  const VerificationRun& r = s.runs[s.chosen];
  const MohrCoulombFit& e = s.delivered.envelope;
  const Material& base = spec.shear_specimen.soil;
  Material soil = base;
  soil.name = "soil_" + spec.name;
  soil.youngs_modulus = r.contact_E;
  soil.friction_angle_deg = r.phi_mu;
  soil.cohesion = r.c_mu;
  soil.tensile_strength = r.t;
  json j = material_to_json(soil);
  json measured = {{"friction_angle_deg", e.phi_deg}, {"cohesion_Pa", e.cohesion_pa}};
  put_or_undefined(measured, "ucs_Pa", s.delivered.ucs, kNoCompressionTest);
  put_or_undefined(measured, "youngs_modulus_Pa", spec.cohesionless() ? NAN : r.E,
                   kNoCompressionTest);
  put_or_undefined(measured, "cohesion_from_ucs_Pa", s.delivered.c_from_ucs,
                   spec.cohesionless() ? kNoCompressionTest : kNoMohrCircle);
  put_interval90(measured, "friction_angle_interval90_deg", e.phi_deg, e.se_phi_deg, s.delivered.dof);
  put_interval90(measured, "cohesion_interval90_Pa", e.cohesion_pa, e.se_cohesion_pa, s.delivered.dof);  // the one writer; tillage reads it back with material_from_json
  j.update(json{
          {"radius_min", spec.shear_specimen.radius_min},
          {"radius_max", spec.shear_specimen.radius_max},
          {"bond_distance_factor", spec.shear_specimen.model.bond_distance_factor},
          // How its specimens were packed: a tillage bed settles the same way.
          {"deposition_friction_deg", deposition_friction_deg(spec.shear_specimen)},
          // What the soil is, as measured on it (not what was aimed at).
          {"macro_friction_angle_deg", e.phi_deg},
          {"macro_cohesion_Pa", e.cohesion_pa},
          {"macro_properties_are",
           "measured: the envelope of the delivered soil's own direct shear tests"},
          {"measured", measured},
          {"target",
           {{"friction_angle_deg", spec.target.friction_angle_deg},
            {"cohesion_Pa", spec.target.cohesion},
            {"youngs_modulus_Pa", spec.target.youngs_modulus}}},
          {"status", status},
          {"bulk_density", spec.target.bulk_density},
          {"adhesion", spec.target.adhesion},
          {"soil_metal_friction_deg", spec.target.soil_metal_friction_deg}});
  return j;
}

json calibration_result_json(const std::string& path, const CalibrationStages& s,
                             double wall_seconds) {
  const CalibrationSpec& spec = s.spec;
  const bool verified = s.delivered.verified();
  const std::string status = verified ? "verified" : "not verified";
  json j;
  j["program"] = "terron";
  j["calibration"] = spec.name;
  j["file"] = path;
  j["status"] = status;
  if (!verified) j["why_not_verified"] = s.delivered.verdict;
  j["target"] = {{"friction_angle_deg", spec.target.friction_angle_deg},
                 {"cohesion_Pa", spec.target.cohesion},
                 {"youngs_modulus_Pa", spec.target.youngs_modulus}};
  j["tolerance"] = {{"friction_deg", spec.friction_tolerance_deg},
                    {"cohesion_fraction", spec.cohesion_tolerance},
                    {"youngs_modulus_fraction", spec.youngs_modulus_tolerance}};
  if (spec.cohesionless())  // a fraction of a target c of 0 means nothing: the tolerance in Pa
    j["tolerance"] = {{"friction_deg", spec.friction_tolerance_deg},
                      {"cohesion_Pa", spec.cohesion_tolerance_pa},
                      {"youngs_modulus_fraction", nullptr}};
  j["specimens"] = specimens_json(spec, s.specimens);
  j["settings"] = settings_json(spec);
  j["modulus_stage"] = modulus_stage_json(spec, s.modulus);
  j["sweep"] = sweep_json(spec, s.sweep, s.fits);
  j["fits"] = fits_json(spec, s.fits);
  j["inversion"] = inversion_json(s);
  json runs = json::array();
  for (const VerificationRun& r : s.runs) runs.push_back(verification_json(r));
  j["verification"] = runs;
  j["result"] = runs[s.chosen];
  j["result"]["chosen_as"] =
      "the verification run closest to the targets, in units of the tolerances";
  j["delivered_soil_check"] = delivered_soil_json(spec, s.delivered);
  // The compression sweep's moduli, or (direct-shear route: no compression
  // sweep) the verification runs' mean moduli.
  std::vector<double> ratios = s.fits.youngs_modulus_ratios;
  if (ratios.empty())
    for (const VerificationRun& r : s.runs)
      if (r.E > 0 && r.contact_E > 0) ratios.push_back(r.E / r.contact_E);
  double ratio_mean = 0;
  for (double r : ratios) ratio_mean += r / double(ratios.size());
  j["youngs_modulus_check"] = {
      {"contact_youngs_modulus_Pa", s.modulus.contact_E},
      {"macro_to_contact_ratio_mean", ratio_mean},
      {"ratios", ratios},
      {"from", s.fits.youngs_modulus_ratios.empty() ? "the verification runs' compression tests"
                                                    : "the compression sweep"},
      {"note",
       "initial modulus of the compression tests (10-50 % of the peak) over the contacts' E"}};
  if (spec.cohesionless())
    j["youngs_modulus_check"] = {
        {"contact_youngs_modulus_Pa", spec.shear_specimen.soil.youngs_modulus},
        {"macro_to_contact_ratio_mean", nullptr},
        {"macro_to_contact_ratio_mean_undefined", kNoCompressionTest}};
  j["soil"] = delivered_soil_record(s, status);
  j["curves"] = s.runner.curves();
  j["cases_run"] = s.runner.cases_run();
  j["cases_reused"] = s.runner.cases_reused();
  j["wall_seconds"] = wall_seconds;
  return j;
}

}  // namespace terron
