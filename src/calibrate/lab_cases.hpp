// The cases of a calibration: one direct shear or unconfined compression test
// at one set of micro parameters, on a shared specimen. Cases run in
// parallel up to the cores, and each result is kept under a hash of its whole
// input (specimen, test settings, micro parameters), so an interrupted
// calibration resumes without rerunning what finished.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "lab/compression.hpp"
#include "lab/direct_shear.hpp"
#include "lab/specimen.hpp"

namespace terron {

struct LabCase {
  enum class Kind { shear, compression } kind = Kind::shear;
  double micro_friction_deg = 0;
  double micro_cohesion = 0;    // Pa
  double tensile_strength = 0;  // Pa
  double youngs_modulus = 0;    // Pa, of the contacts
  double normal_pressure = 0;   // Pa, shear only
  int replicate = 0;            // which specimen: 0 the sweep's, k the one made with seed + k
  std::string label;            // for progress and file names
};

// A bond's shear (c_mu) and tensile (t) strength, Pa.
struct BondStrength {
  double c_mu = 0, t = 0;
};

// One case of a calibration stage (the pressure is used by shear cases only),
// labelled with the stage and its inputs.
LabCase make_lab_case(LabCase::Kind kind, double phi_mu, BondStrength bond, double pressure,
                      double E, const std::string& stage);

// The cases of one verification run at phi_mu: the shear test at each
// pressure on specimens 0 .. shear_replicates - 1 (bonds `shear`), then the
// compression test on specimens 0 .. compression_replicates - 1 (bonds `compression`).
std::vector<LabCase> verification_cases(double phi_mu, BondStrength shear, BondStrength compression,
                                        const std::vector<double>& pressures, double E,
                                        const std::string& stage, int shear_replicates,
                                        int compression_replicates);

// The version of what a case computes, in every cache key and entry, by kind.
// Bump a kind's with any change that alters its results (the physics, a test's
// protocol, what is recorded): entries of the old version are then run again
// rather than reused; a change to one test alone bumps that test's. Physics
// shared by both (the contact law, the integrator) bumps both.
// tests/test_behaviour_guard.cpp refuses to record new behaviour hashes for
// changed lab results without a bump.
//   1: the first cache; 2: the normal stress on the overlap area kept per point
//   and the UCS as the first failure, a peak that was passed (PeakTracker);
//   3: contraction off and the law inlined (every result's last bits);
//   4: the platen servo divides by the contacts' spring and dashpot (walls.hpp).
//   Compression only: 5: a bonded specimen has failed only with 1 % of its bonds
//   broken (PeakTracker), the curve keeps the bonds intact, and the key holds
//   peak_drop and max_strain; 6: a specimen that stays below half its peak for
//   stop_after_strain has failed, however few bonds broke.
constexpr int kShearCaseModelVersion = 4;
constexpr int kCompressionCaseModelVersion = 6;
constexpr int lab_case_model_version(LabCase::Kind kind) {
  return kind == LabCase::Kind::shear ? kShearCaseModelVersion : kCompressionCaseModelVersion;
}

struct LabCaseResult {
  // Shear: peak and residual shear stress; compression: UCS in `peak`.
  double peak = 0, residual = 0, strain_at_peak = 0, youngs_modulus = 0;
  // Shear: the normal stress on the overlap area over the peak's window (Pa).
  double normal_stress_at_peak = 0;
  // Compression: whether the stress fell clearly below the UCS after it (a
  // curve still rising at its end has no strength to report).
  bool peak_passed = true;
  double normal_stress_mean = 0, normal_pressure_max_deviation = 0;
  double inertial_number = 0, kinetic_to_elastic_max = 0, wall_seconds = 0;
  // shear: displacement, tau, sigma (both on the overlap area), platen rise;
  // compression: strain, stress, bonds intact, 0.
  std::vector<std::array<double, 4>> curve;
  int model_version = 0;  // lab_case_model_version of the case's kind
  bool reused = false;
  std::string hash;
};

// The replicate specimens a calibration's cases run on, by replicate (seed +
// k). A map: the stages ask for more as they go (a sequential verdict adds
// specimens until it is decided), the delivered soil's replicates lie beyond
// every verification's, and the setups' pointers must stay valid as it grows.
struct ReplicateSpecimens {
  // What they are made from (replicate k: seed + k) and where they are kept.
  SpecimenSpec shear_spec, compression_spec;
  std::string cache_dir;
  int jobs = 0;  // made at once, one core each; 0: the cores
  std::map<std::size_t, World> shear, compression;
  SpecimenReport shear_report, compression_report;  // of the first seed
  bool shear_reused = false, compression_reused = false;
};

struct LabCaseSetup {
  // Per replicate (index LabCase::replicate; null: not made); element 0 is the sweep's.
  std::vector<const World*> shear_specimens, compression_specimens;
  std::vector<SpecimenSpec> shear_specs, compression_specs;  // geometry and the hashes
  DirectShearSpec shear;
  CompressionSpec compression;
  std::string cache_dir;  // where finished cases are kept; empty: nowhere
  int jobs = 0;           // cases at once; 0: the cores
  bool quiet = false;
  // Where more replicate specimens come from when a stage asks for them
  // (provide_specimens_for); null: the setup's specimens are all there are.
  ReplicateSpecimens* specimen_store = nullptr;
};

// The specimens of the replicates `shear` and `compression` (replicate k: seed
// + k) for each test, loaded from cache_dir or made side by side, up to `jobs`
// at once on one core each (0: the cores); fills setup's specimens and specs,
// which point into `out` (keep it alive while the setup is used), and makes
// `out` the setup's store for more. The count form: replicates 0 .. n - 1.
void make_replicate_specimens(const SpecimenSpec& shear, const SpecimenSpec& compression,
                              const std::vector<std::size_t>& shear_replicates,
                              const std::vector<std::size_t>& compression_replicates,
                              const std::string& cache_dir, int jobs, ReplicateSpecimens& out,
                              LabCaseSetup& setup);
void make_replicate_specimens(const SpecimenSpec& shear, const SpecimenSpec& compression,
                              int shear_replicates, int compression_replicates,
                              const std::string& cache_dir, int jobs, ReplicateSpecimens& out,
                              LabCaseSetup& setup);
std::vector<std::size_t> first_replicates(int n);  // 0 .. n - 1 (at least 0)
// Makes the specimens of the replicates given that the setup does not hold
// yet (nothing when it holds them all). Every rank of an MPI job calls it
// together (rank 0 through provide_specimens_for).
void add_replicate_specimens(const std::vector<std::size_t>& shear,
                             const std::vector<std::size_t>& compression, LabCaseSetup& setup);
// Rank 0, before running `cases`: makes the specimens they need that the setup
// lacks, telling the serving ranks to make theirs with it. Throws when the
// setup has no store to grow.
void provide_specimens_for(const std::vector<LabCase>& cases, LabCaseSetup& setup);

// A verification run's results in verification_cases' order, by specimen:
// peaks[k][q] at pressure q on shear specimen k; UCS and initial modulus of
// compression specimen k.
struct VerificationResults {
  std::vector<std::vector<double>> peaks, sigma;  // sigma: the peaks' normal stresses
  std::vector<double> ucs, moduli;
  std::vector<bool> ucs_passed;  // whether each compression curve passed its peak
};
VerificationResults split_verification(const std::vector<LabCaseResult>& r, std::size_t pressures,
                                       int shear_replicates, int compression_replicates);

// Runs every case (or loads it from the cache); results in the cases' order.
// In an MPI job (calibrate/case_team.hpp) this is rank 0's call: the cases to
// run are spread over the ranks, each running its share on its own cores.
std::vector<LabCaseResult> run_lab_cases(const std::vector<LabCase>& cases,
                                         const LabCaseSetup& setup);
// The other ranks' side: runs the share of every batch rank 0 hands out until
// rank 0 calls end_lab_case_service() (it does nothing without MPI or on
// other ranks). The setup must be the same as rank 0's (checked by hash); it
// grows with rank 0's when a stage asks for more specimens.
void serve_lab_cases(LabCaseSetup& setup);
void end_lab_case_service();
std::string lab_case_hash(const LabCase& c, const LabCaseSetup& setup);

}  // namespace terron
