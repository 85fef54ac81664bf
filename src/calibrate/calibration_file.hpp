// Calibration files (`terron calibrate FILE`): the soil a lab measured, the
// micro-parameter grids to sweep, the two specimens and the two tests, and
// the verification tolerances. Everything is checked before anything runs.
#pragma once
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "calibrate/grid_from_target.hpp"
#include "lab/compression.hpp"
#include "lab/direct_shear.hpp"
#include "lab/specimen.hpp"

namespace terron {

struct CalibrationTarget {
  double friction_angle_deg = 0;       // macro phi the lab measured
  double cohesion = 0;                 // Pa, macro c
  double youngs_modulus = 0;           // Pa, macro E; 0: not given (then only reported)
  double bulk_density = 0;             // kg/m^3, wet; 0: not given (for the tillage soil file)
  double adhesion = 0;                 // Pa, soil-metal c_a (for the tillage soil file)
  double soil_metal_friction_deg = 0;  // delta (for the tillage soil file)
};

// Which test the macro cohesion is calibrated on. `compression`: the paper's
// route (c from the UCS through Mohr-Coulomb, friction on the shear sweep at
// shear_micro_cohesion). `direct_shear`: both phi and c from the envelope of
// the bonded soil sheared at every swept c_mu (the test Table 1 was measured
// with); the UCS is then reported against that envelope, not tuned.
enum class CohesionTest { compression, direct_shear };

// Which specimens the lab tests run on. `file`: the sizes and grains the file
// gives. `paper`: the paper's, for a reference run (docs/model.md: 70 x 60 mm
// direct shear of 1.0-1.5 mm grains sheared 20 mm, 50 x 100 mm compression of
// 1.5-2.0 mm grains); about 50 h on 2 cores (BENCHMARKS.md).
enum class Fidelity { file, paper };

struct CalibrationSpec {
  std::string name, path;
  std::uint64_t seed = 1;
  CalibrationTarget target;
  std::vector<double> micro_friction_deg, normal_pressures, micro_cohesion;
  CohesionTest cohesion_test = CohesionTest::compression;
  Fidelity fidelity = Fidelity::file;
  double shear_micro_cohesion = 0;   // Pa, c_mu of the shear sweep (compression route only)
  double tensile_to_cohesion = 1.0;  // bond tensile strength / c_mu (docs/model.md: open)
  // [sweep] tensile_strength (Pa): the bonds' tensile strength t swept as an
  // axis of its own (direct-shear route only; bond_planes.hpp says why). Empty:
  // t = tensile_to_cohesion c_mu.
  std::vector<double> tensile_strengths;
  bool tensile_swept() const { return !tensile_strengths.empty(); }
  // With t swept: how many times the sweep may grow by one grid step towards
  // a target its box cannot reach (sweep_stage.hpp grid_steps_towards).
  int sweep_extensions_max = 2;
  // [sweep] deposition_friction_deg (deg): packings to try, densest first (the
  // friction the grains settle at; a looser specimen has a lower phi at about
  // the same c: BENCHMARKS.md, "The packing lowers phi at a fixed c"). The bond
  // route's sweep runs at each in turn, and the first whose planes reach the
  // target is kept (packing_choice.hpp). Empty: the specimens' own packing.
  std::vector<double> deposition_candidates_deg;
  bool packing_swept() const { return !deposition_candidates_deg.empty(); }
  // This calibration with both specimens settled at `deposition_deg` (the spec
  // each packing's sweep runs on, and the chosen one's the stages after it).
  CalibrationSpec at_packing(double deposition_deg) const {
    CalibrationSpec s = *this;
    s.shear_specimen.deposition_friction_deg = deposition_deg;
    s.compression_specimen.deposition_friction_deg = deposition_deg;
    return s;
  }
  // t of a case at c_mu on the tied routes.
  double tied_tensile(double c_mu) const { return tensile_to_cohesion * c_mu; }
  SpecimenSpec shear_specimen, compression_specimen;
  DirectShearSpec shear;
  CompressionSpec compression;
  double friction_tolerance_deg = 1.0;  // verification: |phi - target|
  double cohesion_tolerance = 0.05;     // verification: |c / target - 1|
  // A cohesionless target ([target] cohesion = 0: a sand): no bonds, no
  // compression test (the specimen does not stand unconfined), phi calibrated
  // on phi_mu alone, and c judged in Pa, |c| <= cohesion_tolerance_pa
  // ([verification] cohesion_tolerance_pa), since a fraction of 0 is 0.
  double cohesion_tolerance_pa = 5e3;
  bool cohesionless_target = false;  // set by the reader where [target] cohesion = 0
  // [sweep] micro_friction_deg not given: the grid friction_grid_from_target()
  // (a cohesionless target) or bond_grid_from_target() made.
  bool micro_friction_from_target = false;
  // [sweep] micro_cohesion and tensile_strength not given (a bonded target):
  // the grids bond_grid_from_target() made, on the direct-shear route.
  bool bond_grids_from_target = false;
  bool cohesionless() const { return cohesionless_target; }
  // The cohesion tolerance in Pa, whichever way the file gives it.
  double cohesion_tolerance_abs() const {
    return cohesionless() ? cohesion_tolerance_pa : cohesion_tolerance * target.cohesion;
  }
  // How far c is from the target, in units of that tolerance.
  double cohesion_miss(double c_pa) const {
    return (c_pa - target.cohesion) / cohesion_tolerance_abs();
  }
  double youngs_modulus_tolerance = 0.10;
  int max_iterations = 3;  // verification runs (the first is the inversion's)
  // Specimens (seeds seed, seed + 1, ...) each verification test runs on; their
  // mean is what is checked, so its noise falls as 1 / sqrt(replicates).
  int verification_replicates = 1;
  // The most specimens one verification run may shear (0: its first batch
  // alone). A run is sequential like the delivered soil's check: while its phi
  // (or, on the direct-shear route, its c) interval straddles the edge of its
  // tolerance it adds verification_replicates specimens more, so that the
  // iterations are steered by estimates that can tell on from off target.
  int verification_replicates_max_ = 0;
  int verification_replicates_max() const {
    return std::max(verification_replicates_max_, verification_replicates);
  }
  // Specimens each verification compression test runs on (0: as many as the
  // shear test): compression tests cost a tenth of a shear envelope, and the
  // UCS of one specimen scatters by ~10 %.
  int verification_compression_replicates = 0;
  int compression_replicates() const {
    if (cohesionless()) return 0;
    return verification_compression_replicates > 0 ? verification_compression_replicates
                                                   : verification_replicates;
  }
  // Specimens the delivered soil is sheared on for the verdict (0: as many as
  // a verification run): the 90 % interval narrows as 1/sqrt of them, and on a
  // 24 mm box one specimen's phi scatters by 3-7 deg (BENCHMARKS.md).
  int verification_delivered_replicates = 0;
  int delivered_replicates() const {
    return verification_delivered_replicates > 0 ? verification_delivered_replicates
                                                 : verification_replicates;
  }
  // The most specimens the delivered soil's check may use (0: the first batch
  // alone). The check is sequential: while an interval straddles the edge of
  // its tolerance it adds delivered_replicates() specimens more, made then.
  int verification_delivered_replicates_max = 0;
  int delivered_replicates_max() const {
    return std::max(verification_delivered_replicates_max, delivered_replicates());
  }
  bool allow_extrapolation = false;
  bool calibrate_youngs_modulus = false;
  // Shear verification with the inverted c_mu instead of the sweep's
  // shear_micro_cohesion (off: friction is verified as it was calibrated).
  bool verify_shear_with_inverted_cohesion = false;
  bool cohesion_from_shear() const { return cohesion_test == CohesionTest::direct_shear; }
  // Shear sweep cases per micro-friction: one envelope (compression route) or
  // one per swept c_mu (and t, where swept) (direct-shear route).
  std::size_t shear_envelopes_per_friction() const {
    return cohesion_from_shear()
               ? micro_cohesion.size() * (tensile_swept() ? tensile_strengths.size() : 1)
               : 1;
  }
};

// Reads and validates; throws terron::Error naming file, line, key and value.
CalibrationSpec read_calibration_file(const std::string& path);
// What `terron check` prints for a calibration file.
std::string describe_calibration(const CalibrationSpec& spec);

}  // namespace terron
