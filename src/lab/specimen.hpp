// Virtual soil specimens made as the paper makes them (the paper; docs/model.md):
// seeds on a hexagonal close-packed lattice inside the container, radii
// uniform in [r_min, r_max], deposition under gravity until at rest (kinetic
// ratio criterion), optional compression and release by a platen, trimming to
// the target height, and bonds formed between touching particles.
#pragma once
#include <string>

#include "contact/contact_model.hpp"
#include "contact/material.hpp"
#include "world/world.hpp"

namespace terron {

struct SpecimenSpec {
  double diameter = 0.05;                           // container [m]
  double height = 0.10;                             // target height after trimming [m]
  double radius_min = 1.5e-3, radius_max = 2.0e-3;  // [m]
  std::int64_t seeds = 0;                           // lattice seeds; 0: enough to reach the height
  std::uint64_t seed = 1;
  Material soil;
  Material wall;  // container, platens
  ContactModel model;
  double settle_kinetic_ratio = 1e-4;  // "at rest": KE / sum(m g r) below this
  double settle_max_time = 1.0;        // s
  bool progress = false;               // deposition progress on stderr (not hashed)
  double local_damping = 0.2;          // during deposition
  double precompression = 0.0;         // Pa by a platen, then released; 0: none
  bool form_bonds = true;              // only with cohesion = "bond"
  double time_step_fraction = 0.2;     // of the critical step
  // The grains' friction while they are deposited [deg]; < 0: the soil's own.
  // It sets how densely they pack (a lab's specimen preparation); the
  // specimen keeps the soil's friction afterwards.
  double deposition_friction_deg = -1.0;
};

// The friction the grains settle with [deg].
inline double deposition_friction_deg(const SpecimenSpec& s) {
  return s.deposition_friction_deg >= 0 ? s.deposition_friction_deg : s.soil.friction_angle_deg;
}

// A deposition friction a file may give [deg] (-1: not given, the soil's own),
// and the rule as the error messages state it.
inline bool valid_deposition_friction_deg(double phi) {
  return phi == -1.0 || (phi >= 0 && phi < 60);
}
inline constexpr const char* kDepositionFrictionRange = "allowed: 0 <= phi < 60 deg";

struct SpecimenReport {
  std::size_t seeds = 0, particles = 0, bonds = 0;
  double height = 0;        // top of the highest particle [m]
  double porosity = 0;      // 1 - solid volume / container volume to the height
  double coordination = 0;  // mean contacts per particle
  double settle_time = 0;   // simulated deposition time [s]
};

// Builds the container as walls named "base" and "mould" (a cylinder), and
// fills it. Extra walls (shear box halves, platens) are the tests' business.
World make_specimen(const SpecimenSpec& spec, SpecimenReport& report);
// Porosity and coordination of a specimen inside a cylinder of this diameter.
void measure_specimen(const World& w, double diameter, SpecimenReport& report);
// Runs at least min_time, then until KE/sum(m g r) < ratio (checked every 100
// steps) or max_time; returns the time used.
// With a label, shows progress on stderr every 10 s of wall time (a long
// deposition is otherwise silent for minutes).
double settle(World& w, double kinetic_ratio_limit, double max_time, double min_time = 0.0,
              const char* progress_label = nullptr);

}  // namespace terron
