// Calibration files (`terron calibrate FILE`): the soil a lab measured, the
// micro-parameter grids to sweep, the two specimens and the two tests, and
// the verification tolerances. Everything is checked before anything runs.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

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

struct CalibrationSpec {
  std::string name, path;
  std::uint64_t seed = 1;
  CalibrationTarget target;
  std::vector<double> micro_friction_deg, normal_pressures, micro_cohesion;
  double shear_micro_cohesion = 0;   // Pa, c_mu of the shear sweep (docs/model.md: open)
  double tensile_to_cohesion = 1.0;  // bond tensile strength / c_mu (docs/model.md: open)
  SpecimenSpec shear_specimen, compression_specimen;
  DirectShearSpec shear;
  CompressionSpec compression;
  double friction_tolerance_deg = 1.0;  // verification: |phi - target|
  double cohesion_tolerance = 0.05;     // verification: |c / target - 1|
  double youngs_modulus_tolerance = 0.10;
  int max_iterations = 3;  // verification runs (the first is the inversion's)
  // Specimens (seeds seed, seed + 1, ...) each verification test runs on; their
  // mean is what is checked, so its noise falls as 1 / sqrt(replicates).
  int verification_replicates = 1;
  // Specimens each verification compression test runs on (0: as many as the
  // shear test): compression tests cost a tenth of a shear envelope, and the
  // UCS of one specimen scatters by ~10 %.
  int verification_compression_replicates = 0;
  int compression_replicates() const {
    return verification_compression_replicates > 0 ? verification_compression_replicates
                                                   : verification_replicates;
  }
  bool allow_extrapolation = false;
  bool calibrate_youngs_modulus = false;
  // Shear verification with the inverted c_mu instead of the sweep's
  // shear_micro_cohesion (off: friction is verified as it was calibrated).
  bool verify_shear_with_inverted_cohesion = false;
};

// Reads and validates; throws terron::Error naming file, line, key and value.
CalibrationSpec read_calibration_file(const std::string& path);
// What `terron check` prints for a calibration file.
std::string describe_calibration(const CalibrationSpec& spec);

}  // namespace terron
