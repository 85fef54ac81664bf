// Stages 3 and 4 of a calibration: the inversion of the sweep's relations for
// the target, and the verification runs that correct the micro parameters
// until the tuned tests meet the target (the bonded direct shear for both on
// the direct-shear route; shear at the sweep's c_mu for friction and the UCS
// for c on the compression route); then the check of the delivered soil
// itself: the bonded soil sheared at the sweep's pressures, its envelope's
// phi and c judged by their 90 % intervals, and its UCS against that
// envelope through Mohr-Coulomb (required on the compression route).
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibrate/calibration_file.hpp"
#include "calibrate/case_runner.hpp"
#include "calibrate/fits.hpp"
#include "calibrate/modulus_stage.hpp"
#include "calibrate/sweep_stage.hpp"

namespace terron {

struct InversionStage {
  Inversion inversion;                    // c_mu with the c lines' intercept (what is used)
  double c_mu_through_origin = 0;         // c / (a phi_mu^2 + b): for the record
  double friction_line_se_at_phi_mu = 0;  // how well the sweep knows phi there, deg
  // Direct-shear route: the closest point of the relations to the target
  // (reachable or not, with the values they predict there).
  bool shear_route = false;
  ClosestInversion closest;
};
// Throws std::exception (domain_error / invalid_argument) with the reason.
InversionStage invert_for_target(const CalibrationSpec& spec, const SweepFits& fits);

// An envelope's phi and (with_cohesion) c against the target and their
// tolerances: what the sequential verdicts decide on (fits.hpp decide()).
std::vector<IntervalCheck> envelope_checks(const CalibrationSpec& spec, const MohrCoulombFit& e,
                                           bool with_cohesion);

struct VerificationRun {
  int iteration = 0;
  double phi_mu = 0, c_mu = 0, shear_c_mu = 0, contact_E = 0;  // deg, Pa, Pa, Pa
  double t = 0, shear_t = 0;  // the bonds' tensile strength in compression and shear, Pa
  bool extrapolated = false;  // phi_mu, c_mu or t outside the swept ranges
  std::vector<std::vector<double>> peaks, sigma;  // [replicate][pressure], Pa
  int batches = 0;                                // looks of the sequential run
  std::vector<double> ucs, moduli;                // per compression replicate, Pa
  std::size_t ucs_not_passed = 0;                 // replicates left out: no peak passed
  AchievedProperties achieved;
  double E = 0;  // mean initial modulus of the compression replicates, Pa
  double friction_error_deg = 0, cohesion_error = 0, youngs_modulus_error = 0;
  bool within_tolerance = false;                    // the point estimates of the tuned tests
  // Each estimate within half its tolerance or within its standard error, or
  // its own 90 % interval within the whole: where the iterations end. A run merely within tolerance
  // hands on a soil the delivered check cannot pass at its most specimens (verification_stage.cpp).
  bool centred = false;
  nlohmann::json notes = nlohmann::json::object();  // pooled line, refused correction
};

// Runs up to spec.max_iterations verification runs from the inversion, at
// the modulus stage's contacts' E (corrected after each run where the
// modulus is calibrated).
std::vector<VerificationRun> run_verification(const CalibrationSpec& spec, CaseRunner& runner,
                                              const SweepFits& fits, const InversionStage& inv,
                                              const ModulusStage& modulus, bool quiet);
// The run closest to the target in units of the tolerances.
std::size_t closest_run(const CalibrationSpec& spec, const std::vector<VerificationRun>& runs);

struct DeliveredSoilCheck {
  std::vector<std::vector<double>> peaks, sigma;  // bonded shear, [replicate][pressure]
  MohrCoulombFit envelope;                        // through every replicate's peaks
  double dof = 0;                                 // of the envelope fit
  double ucs = 0, se_ucs = 0, ucs_dof = 0;        // the chosen run's compression replicates
  double c_from_ucs = 0, se_c_from_ucs = 0;       // Mohr-Coulomb with the envelope's phi
  bool friction_ok = false, cohesion_ok = false, ucs_consistent = false, modulus_ok = true;
  // The compression route tunes c on the UCS, so the UCS must agree with the
  // envelope; the direct-shear route reports it beside the envelope.
  bool ucs_required = true;
  bool verified() const {
    return friction_ok && cohesion_ok && (ucs_consistent || !ucs_required) && modulus_ok;
  }
  std::string verdict;  // what matched and by how much the rest is off
  int batches = 0;      // looks of the sequential check
  std::string stopped_because;
  // Undecided at the most specimens: about how many would decide it (0: decided).
  double specimens_to_decide = 0;
};
// The delivered soil's shear cases: the sweep's pressures on specimens of its
// own, `count` of them from its `first` (replicates after the most a
// verification run may use: seeds after theirs). Without first and count: its
// first batch.
std::vector<LabCase> delivered_soil_cases(const CalibrationSpec& spec,
                                          const VerificationRun& chosen, int first, int count);
std::vector<LabCase> delivered_soil_cases(const CalibrationSpec& spec,
                                          const VerificationRun& chosen);
// The shear replicates a calibration makes before its sweep: the
// verification's first batch and the delivered soil's (the sequential stages
// make their later ones when they ask for them).
std::vector<std::size_t> shear_replicates_made_first(const CalibrationSpec& spec);
DeliveredSoilCheck check_delivered_soil(const CalibrationSpec& spec, CaseRunner& runner,
                                        const VerificationRun& chosen, bool quiet);

nlohmann::json verification_json(const VerificationRun& r);
// Adds `key`: [value - t se, value + t se], the 90 % interval with Student's t
// at dof, to j; with no degrees of freedom left (a line through two points)
// the interval is null and `key`_undefined says why.
void put_interval90(nlohmann::json& j, const std::string& key, double value, double se, double dof);
nlohmann::json delivered_soil_json(const CalibrationSpec& spec, const DeliveredSoilCheck& d);

}  // namespace terron
