// Unconfined compression of a cylindrical specimen (the paper's "biaxial"
// test, docs/model.md): the mould is removed and a top platen is driven down at a
// constant speed to a vertical strain; axial stress against strain gives the
// peak (UCS), the strain at the peak and the initial Young's modulus.
#pragma once
#include <limits>
#include <vector>

#include "world/world.hpp"

namespace terron {

struct CompressionSpec {
  double platen_velocity = 0.05;  // m/s (the paper's 1 mm/min is far too slow, docs/model.md)
  double final_strain = 0.20;
  double stop_below_fraction_of_peak = 0.0;  // >0: stop once past the peak and below this
  // ... for this much strain without a break: the first grain the platen meets
  // gives a blip (measured: 24 Pa, then 0) that is not the peak.
  double stop_after_strain = 0.005;
  double record_every_strain = 1e-4;  // the peak comes at ~0.2-0.5 % strain: resolve the rise
  // The UCS is a peak that was passed: the first peak after which the stress
  // falls to (1 - peak_drop) of it (PeakTracker), or, with a stop below a
  // fraction of the peak, one the stress stayed below for stop_after_strain
  // (the specimen fell apart, however few bonds broke). A curve without one by
  // final_strain is compressed further, up to max_strain (0: twice
  // final_strain); one still without one there has no strength (peak_passed
  // false, ucs then the largest stress seen).
  double peak_drop = 0.1;
  // A bonded specimen has failed only once this fraction of its bonds has
  // broken (PeakTracker::broken_bonds_min).
  double failure_broken_bonds = 0.01;
  double max_strain = 0.0;
  bool progress = false;              // a progress line on stderr every 10 s
};

struct CompressionPoint {
  double strain;            // -
  double stress;            // Pa, platen force / (pi R^2)
  std::size_t bonds = 0;    // bonds intact at this point
};

struct CompressionResult {
  std::vector<CompressionPoint> curve;
  double ucs = 0, strain_at_peak = 0;  // the largest stress and where; the UCS if peak_passed
  bool peak_passed = false;
  double youngs_modulus =
      0;  // Pa, least-squares slope between 10 % and 50 % of the peak, before it
  double inertial_number = 0, kinetic_to_elastic_max = 0;
  double wall_seconds = 0;
  std::int64_t steps = 0;
  double height0 = 0;
  std::size_t particles = 0;
};

// The initial Young's modulus of a stress-strain curve (Pa): the slope of the
// rise that first reaches 50 % of the peak, between 10 % and 50 % of it.
double initial_modulus(const std::vector<CompressionPoint>& curve, double ucs,
                       double strain_at_peak);

// Whether a test recording `curve` is past its peak: every point over the last
// `window` of strain (and at least two) lies below fraction x the peak, and
// the strain is beyond twice the peak's.
bool past_the_peak(const std::vector<CompressionPoint>& curve, double ucs, double strain_at_peak,
                   double fraction, double window);

// The UCS is the first failure: the largest stress before the stress first
// falls to (1 - drop) of it with the specimen broken. Later, higher peaks are
// the broken specimen re-jamming between the rigid platens (measured on the
// Table 1 specimen: first failure 174 kPa at 1.08 % strain, falling 28 %, then
// 240 kPa and rising at 1.5 %), and they hardly depend on the bonds' tensile
// strength, which the first failure does. A peak below `floor` (the column's
// own weight on its base, twice over, and for bonds a fiftieth of their
// strength: failure_floor) is the platen seating on the top grains.
//
// Broken means, for a bonded specimen, that broken_bonds_min of the bonds it
// started with have broken. Falls of 10-60 % with fewer are not the specimen's
// failure: the intact specimen rebounding from the platen (no bond broken: the
// stress falls to zero and the peak is the same to the last digit whatever the
// bonds' strength) and the rough top's grains giving way (2-8 bonds of
// 2,400), after which the stress rises past that peak. Measured on the 20 mm
// specimens of five calibrated soils (20 curves, 11 with such falls): the
// falls before a higher stress had 0-0.9 % of the bonds broken, at 0.02-0.89
// of the UCS; the failures 1.0-3.1 %; the UCS is the same for a threshold of
// 1 % and 2 % (at 0.5 % four of the 20 change; BENCHMARKS.md, "The UCS is the
// specimen's failure").
struct PeakTracker {
  double drop = 0.1, floor = 0;
  std::size_t bonds_at_start = 0;  // 0: not bonded, the fall alone shows the failure
  double broken_bonds_min = 0.01;  // fraction of bonds_at_start
  double largest = 0, strain_at_largest = 0;
  double lowest_after = std::numeric_limits<double>::infinity();
  bool failed = false;  // latched: largest is then the UCS
  void add(double strain, double stress, std::size_t bonds_intact);
  bool passed() const { return failed; }
  // Whether the test has a UCS when it stopped past the peak (the stress below
  // a fraction of a peak for a while, past_the_peak) or not: a specimen that
  // fell apart has failed however few bonds broke, unless its peak was only
  // the platen's seating (below the floor).
  bool passed_or_fell_apart(bool stopped_past_the_peak) const {
    return failed || (stopped_past_the_peak && largest > floor);
  }
};

// The stress a peak must exceed to count as the specimen's failure: twice the
// column's weight on its base, and for a bonded soil 0.02 of its weaker bond
// strength (the platen's seating peaks lie below it).
double failure_floor(const World& specimen, double area);

CompressionResult run_unconfined_compression(World specimen, double diameter,
                                             const CompressionSpec& spec);

}  // namespace terron
