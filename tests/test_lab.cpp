// The virtual lab tests on CI-sized specimens: the specimen generator, the
// direct shear servo and strength trends, and unconfined compression.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "core/error.hpp"
#include "lab/compression.hpp"
#include "lab/direct_shear.hpp"
#include "lab/specimen.hpp"
#include "lab/specimen_cache.hpp"

using namespace terron;

static SpecimenSpec small_spec(double diameter, double height, std::uint64_t seed = 3) {
  SpecimenSpec s;
  s.diameter = diameter;
  s.height = height;
  s.radius_min = 1.0e-3;
  s.radius_max = 1.5e-3;
  s.seed = seed;
  s.soil.name = "soil";
  s.soil.friction_angle_deg = 20;
  s.soil.damping_normal = 0.3;
  s.soil.damping_tangential = 0.3;
  s.soil.cohesion = 50e3;
  s.soil.tensile_strength = 50e3;
  s.wall.name = "steel";
  s.wall.youngs_modulus = 210e9;
  s.wall.density = 7850;
  s.wall.friction_angle_deg = 15.3;
  s.model.cohesion = CohesionModel::bond;
  s.local_damping = 0.4;
  return s;
}

// One shear specimen for every test in this file, as a sweep reuses one.
static const World& shear_specimen(SpecimenReport* out = nullptr) {
  static SpecimenReport rep;
  static const World w = [] {
    SpecimenSpec s = small_spec(0.024, 0.018);
    s.model.cohesion = CohesionModel::none;  // frictional: the envelope through the origin
    return make_specimen(s, rep);
  }();
  if (out) *out = rep;
  return w;
}

TEST(Specimen, ReproducibleAndReachesCountAndHeight) {
  SpecimenReport a, b;
  const World wa = make_specimen(small_spec(0.012, 0.009, 9), a);
  const World wb = make_specimen(small_spec(0.012, 0.009, 9), b);
  EXPECT_EQ(wa.state_hash(), wb.state_hash());
  EXPECT_EQ(a.particles, b.particles);
  // Trimmed at the target height: the top lies within one diameter above it.
  EXPECT_GT(a.height, 0.009 - 3.0e-3);
  EXPECT_LT(a.height, 0.009 + 1.5e-3 + 1e-9);
  // Porosity to the top grain: no random packing is denser than 0.64 solid
  // (porosity 0.36), and a deposit that has not settled still holds the
  // seeding column's ~2.6x height (porosity ~0.85). Between them the ~53
  // grains of this D/d ~ 5 mould are mostly wall layer and rough top:
  // measured 0.586-0.618 over seeds 9-14 (0.49-0.60 in the slab 3-6 mm up),
  // so a bound tighter than the seeds' own spread would test the seed.
  EXPECT_GT(a.porosity, 0.36);
  EXPECT_LT(a.porosity, 0.68);
  EXPECT_GT(a.coordination, 2.0);   // wall contacts not counted; small mould
  EXPECT_GT(a.bonds, a.particles);  // cohesive: bonds formed at trimming
  EXPECT_LT(a.particles, a.seeds);  // some were trimmed
  SpecimenReport c;
  const World wc = make_specimen(small_spec(0.012, 0.009, 10), c);
  EXPECT_NE(wa.state_hash(), wc.state_hash());  // the seed matters
}

// A lab controls a specimen's density by how it is prepared; here by the
// grains' friction while they settle. Frictionless spheres settle towards
// random close packing (porosity 0.36 in bulk), frictional ones stop looser
// (random loose packing, about 0.44 at 30 deg and above: Silbert, Phys. Rev.
// E 74, 2006); the mould's wall layer adds to both. Measured on this 12 x 9 mm
// mould, seeds 3-6: 0.50-0.54 against 0.59-0.66 (gaps 0.05-0.15), so the bound
// is 0.03.
TEST(Specimen, DepositionFrictionSetsThePackingAndTheSoilKeepsItsOwn) {
  SpecimenSpec s = small_spec(0.012, 0.009, 3);
  s.soil.friction_angle_deg = 0.1;
  SpecimenReport plain, slippery, rough;
  const World wp = make_specimen(s, plain);
  s.deposition_friction_deg = 0.1;  // the soil's own: the same specimen, bit for bit
  const World ws = make_specimen(s, slippery);
  EXPECT_EQ(wp.state_hash(), ws.state_hash());
  SpecimenSpec unset = s;
  unset.deposition_friction_deg = -1;
  EXPECT_EQ(specimen_hash(s), specimen_hash(unset));  // one specimen: one cache entry
  s.deposition_friction_deg = 30.0;
  EXPECT_NE(specimen_hash(s), specimen_hash(unset));  // another specimen, cached apart
  // A softening bond is another soil; the brittle one (0) writes no key, so specimens
  // cached before the key keep their names (checked on a 20 x 40 mm specimen of
  // 2026-12-24 05:02: reused, its compression curve byte-identical).
  SpecimenSpec softening = unset;
  softening.soil.bond_softening = 5.0;
  EXPECT_NE(specimen_hash(softening), specimen_hash(unset));
  const World wr = make_specimen(s, rough);
  EXPECT_DOUBLE_EQ(wr.materials[0].friction_angle_deg, 0.1);  // tested at the soil's friction
  std::printf("porosity: deposited at 0.1 deg %.4f, at 30 deg %.4f\n", slippery.porosity,
              rough.porosity);
  EXPECT_GT(rough.porosity, slippery.porosity + 0.03);
}

static DirectShearResult shear(double pressure, double friction_deg) {
  World w = shear_specimen();
  w.materials[0].friction_angle_deg = friction_deg;
  w.prepare();
  DirectShearSpec ds;
  ds.normal_pressure = pressure;
  ds.shear_velocity = 0.02;  // the default rate (rate study in BENCHMARKS.md)
  ds.shear_distance = 0.002;
  return run_direct_shear(w, 0.024, 0.018, ds);
}

// The PI servo on the smoothed contact stiffness holds the platen force,
// averaged per 0.2 mm of shear. Since it pays for the contacts' dashpots
// (2026-12-22) it measures 0.7-2.8 % on these three tests and 0.3-3.1 % over
// 48 bonded calibration tests; before, it oscillated step by step (4.7 % here,
// a median of 24 % on the bonded tests). This CI box (~25 grains under the
// platen) is held to 4 %.
TEST(DirectShear, ServoHoldsPressureAndStrengthGrowsWithPressureAndFriction) {
  // Micro-friction 3 against 30 deg: a gap well above the peak's noise on
  // ~500 grains (20 against 35 deg came out within it: 24.1 and 23.5 kPa).
  const DirectShearResult low = shear(30e3, 3);
  const DirectShearResult high = shear(90e3, 3);
  const DirectShearResult rough = shear(30e3, 30);
  for (const auto* r : {&low, &high, &rough}) {
    std::printf("servo: max deviation %.4f, consolidated in %.4f s\n",
                r->normal_pressure_max_deviation, r->consolidation_seconds);
    EXPECT_LT(r->normal_pressure_max_deviation, 0.04);
    EXPECT_GT(r->curve.size(), 10u);
    // At rest on its pressure well before the limit (0.2 s): a servo that
    // oscillated step by step never settled and always ran to it.
    EXPECT_LT(r->consolidation_seconds, 0.1);
  }
  EXPECT_NEAR(low.normal_stress_mean, 30e3, 0.01 * 30e3);          // the integral term: no bias
  EXPECT_GT(high.peak_shear_stress, 2.0 * low.peak_shear_stress);  // ~3x for a frictional soil
  EXPECT_GT(rough.peak_shear_stress, 1.2 * low.peak_shear_stress);
  // A frictional soil: tau/sigma at the peak of order tan(11..50 deg).
  const double mu = low.peak_shear_stress / 30e3;
  EXPECT_GT(mu, 0.2);
  EXPECT_LT(mu, 1.2);
  EXPECT_LT(low.inertial_number, 1e-2);
}

TEST(DirectShear, OverlapAreaOfTwoCircles) {
  const double R = 0.035;
  EXPECT_NEAR(circle_overlap_area(R, 0), M_PI * R * R, 1e-15);
  EXPECT_NEAR(circle_overlap_area(R, 2 * R), 0, 1e-15);
  // d = R: 2R^2 acos(1/2) - (R/2) sqrt(3) R = R^2 (2 pi/3 - sqrt(3)/2).
  EXPECT_NEAR(circle_overlap_area(R, R), R * R * (2 * M_PI / 3 - std::sqrt(3.0) / 2), 1e-15);
}

// A plateau with an alternating rattle: over an even number of points the
// rattle cancels exactly, so the windowed peak is the plateau, where the raw
// peak is plateau + rattle.
TEST(DirectShear, WindowedPeakAveragesTheRattleOutAndMatchesBruteForce) {
  std::vector<double> x, y;
  const double plateau = 20e3, rattle = 6e3, dx = 2e-4;
  for (int i = 0; i <= 20; ++i) {
    x.push_back(i * dx);
    // Rising to half the plateau over the first 0.8 mm, then the plateau
    // rattling by +- rattle.
    y.push_back(i < 5 ? plateau * i / 10.0 : plateau + (i % 2 ? rattle : -rattle));
  }
  double at = 0;
  EXPECT_DOUBLE_EQ(peak_of_moving_mean(x, y, 0.0, &at), plateau + rattle);
  EXPECT_NEAR(at, 5 * dx, 1e-15);  // the first rattle peak after the rise, i = 5
  // 1.4 mm spans 8 points: every window on the plateau averages to the plateau.
  EXPECT_NEAR(peak_of_moving_mean(x, y, 1.4e-3, &at), plateau, 1e-9);
  // Brute force on a random curve: every start point's window mean, largest.
  std::vector<double> r(x.size());
  std::uint64_t state = 12345;
  for (double& v : r) v = double((state = state * 6364136223846793005ull + 1) >> 11) * 0x1p-53;
  for (int span = 0; span <= 10; ++span) {
    double best = -1;
    for (int i = 0; i + span <= 20; ++i) {
      double sum = 0;
      for (int j = i; j <= i + span; ++j) sum += r[std::size_t(j)];
      best = std::max(best, sum / (span + 1));
    }
    EXPECT_NEAR(peak_of_moving_mean(x, r, span * dx, nullptr), best, 1e-15) << span;
  }
  EXPECT_THROW(peak_of_moving_mean(x, y, 5e-3), Error);  // longer than the 4 mm curve
}

static CompressionResult compress(double cohesion, bool bonds) {
  // The specimen is bonded at a nominal strength; each test sets its own.
  SpecimenSpec s = small_spec(0.016, 0.024, 5);
  if (!bonds) s.model.cohesion = CohesionModel::none;
  static std::map<bool, World> cache;  // one specimen per bond choice, as a sweep reuses it
  static std::map<bool, SpecimenReport> reps;
  if (!cache.count(bonds)) cache.emplace(bonds, make_specimen(s, reps[bonds]));
  World w = cache.at(bonds);
  w.materials[0].cohesion = cohesion;
  w.materials[0].tensile_strength = cohesion;
  w.prepare();
  CompressionSpec cs;
  cs.platen_velocity = 0.02;
  cs.final_strain = 0.08;
  cs.stop_below_fraction_of_peak = 0.6;
  return run_unconfined_compression(w, 0.016, cs);
}

// In the calibration's range of bond strengths (c_mu 0.3 and 0.9 MPa; the
// sweeps span 0.2-1.6 MPa). Measured at 0.02 m/s on 16 x 24 and 20 x 40 mm,
// seeds 5-7, with the UCS the failure that breaks bonds (PeakTracker): 33-79
// kPa at 0.3 MPa, 215-274 kPa at 0.9 MPa, a ratio of 3.0-6.5 (before that
// rule, 16-33 and 78-237 kPa: 2.4-10). The initial modulus at 0.9 MPa was
// 11.6-13.0 MPa on five of the six and 2.8 on one whose rise to 50 % of
// the UCS holds a false peak; at 0.3 MPa 1.9-11.7 MPa, for the same reason.
TEST(UnconfinedCompression, NoCohesionNoStrengthAndUcsGrowsWithMicroCohesion) {
  const CompressionResult none = compress(0.0, true);  // bonds of zero strength
  const CompressionResult c1 = compress(0.3e6, true);
  const CompressionResult c2 = compress(0.9e6, true);
  // Without cohesion the column has only its own weight's worth of strength:
  // rho g H ~ 2650 * 9.81 * 0.024 * (1 - n) ~ 300 Pa, against tens of kPa.
  EXPECT_LT(none.ucs, 0.05 * c1.ucs);
  EXPECT_GT(c1.ucs, 3e3);
  EXPECT_TRUE(c1.peak_passed && c2.peak_passed);
  // Stronger bonds, a stronger specimen, by more than the seeds' scatter
  // (the smallest ratio measured, 2.4 for a 3x stronger bond).
  EXPECT_GT(c2.ucs, 1.5 * c1.ucs);
  // The initial modulus is a fraction of the contacts' E (53.9 MPa): a loose
  // packing of bonded spheres, E_macro / E_contact ~ 0.1-0.5 (Liao/Hentz);
  // measured 0.24 here at 0.9 MPa (at 0.3 MPa 0.035: a false peak in its rise).
  EXPECT_GT(c2.youngs_modulus, 0.1 * 53.9e6);
  EXPECT_LT(c2.youngs_modulus, 0.5 * 53.9e6);
  EXPECT_GT(c1.youngs_modulus, 0.0);
  EXPECT_GT(c1.strain_at_peak, 0.0);
  EXPECT_LT(c1.inertial_number, 1e-2);
}

// A sweep reuses one specimen: the second request loads the saved checkpoint
// (same bits), and a changed setting makes a different specimen file.
TEST(Specimen, SavedOnceAndReusedBitForBit) {
  const std::string dir = ::testing::TempDir() + "terron_specimen_cache";
  std::filesystem::remove_all(dir);
  const SpecimenSpec s = small_spec(0.012, 0.009, 9);
  SpecimenReport a, b;
  bool reused = true;
  const World made = load_or_make_specimen(s, dir, a, &reused);
  EXPECT_FALSE(reused);
  const World loaded = load_or_make_specimen(s, dir, b, &reused);
  EXPECT_TRUE(reused);
  EXPECT_EQ(made.state_hash(), loaded.state_hash());
  EXPECT_EQ(a.particles, b.particles);
  EXPECT_DOUBLE_EQ(a.porosity, b.porosity);
  // The loaded specimen steps exactly as the made one.
  World x = made, y = loaded;
  x.run_steps(200);
  y.run_steps(200);
  EXPECT_EQ(x.state_hash(), y.state_hash());
  SpecimenSpec other = s;
  other.soil.friction_angle_deg += 1;  // deposition depends on it
  EXPECT_NE(specimen_hash(other), specimen_hash(s));
  std::filesystem::remove_all(dir);
}

// The initial modulus is the slope of the first rise: a linear rise of 8 MPa
// to a first peak, then a plateau with a higher spike late (the shape of the
// paper-sized specimen at c_mu 80 kPa) must give 8 MPa exactly, where a fit
// over all points between 10 % and 50 % of the late peak went negative.
TEST(UnconfinedCompression, InitialModulusIsTheSlopeOfTheFirstRise) {
  const double E = 8e6;
  std::vector<CompressionPoint> curve;
  for (int k = 0; k <= 12; ++k) curve.push_back({k * 1e-4, E * k * 1e-4});  // up to 9.6 kPa
  for (int k = 0; k < 200; ++k)                                             // a plateau of 3-10 kPa
    curve.push_back({2e-3 + k * 5e-4, 6.5e3 + 3.5e3 * std::sin(0.7 * k)});
  curve.push_back({0.116, 16.7e3});  // the late maximum
  curve.push_back({0.12, 5e3});
  EXPECT_NEAR(initial_modulus(curve, 16.7e3, 0.116), E, 1e-9 * E);
  // The specimen rebounding off the platen first (3 kPa and back to zero, a
  // peak above 10 % of the 29 kPa UCS): the rise that reaches 50 % is the fit.
  std::vector<CompressionPoint> rebound = {{1e-4, 0.0}, {2e-4, 3e3}, {3e-4, 1e3}, {4e-4, 0.0}};
  for (int k = 0; k <= 36; ++k) rebound.push_back({5e-4 + k * 1e-4, E * k * 1e-4});  // to 28.8 kPa
  rebound.push_back({4.2e-3, 29e3});
  rebound.push_back({4.3e-3, 20e3});
  EXPECT_NEAR(initial_modulus(rebound, 29e3, 4.2e-3), E, 1e-9 * E);
  // A curve whose first point above 10 % is already above 50 %: no slope.
  EXPECT_EQ(initial_modulus({{0.0, 0.0}, {1e-3, 1e4}}, 1e4, 1e-3), 0.0);
}

// The early stop of a compression test: a first-contact blip (24 Pa, then 0,
// as a 20 x 40 mm specimen's platen met one grain) is not a peak to stop
// after; a real drop is, once it has lasted the window (0.5 % strain).
TEST(UnconfinedCompression, StopsAfterARealPeakNotAFirstContactBlip) {
  std::vector<CompressionPoint> blip;
  for (int k = 0; k <= 8; ++k) blip.push_back({k * 1e-4, 0.0});
  blip.push_back({9e-4, 24.0});
  for (int k = 10; k <= 40; ++k) {
    blip.push_back({k * 1e-4, 0.0});
    // The old rule (twice the peak's strain, below half the peak) stopped here at 1.9e-3.
    EXPECT_FALSE(past_the_peak(blip, 24.0, 9e-4, 0.5, 0.005)) << "strain " << k * 1e-4;
  }
  std::vector<CompressionPoint> real;
  for (int k = 0; k <= 30; ++k) real.push_back({k * 1e-4, 100e3 * k / 30.0});  // peak 100 kPa
  for (int k = 31; k <= 120; ++k) {
    real.push_back({k * 1e-4, 30e3});
    // Below half the peak from 3.1e-3 on: past it once 0.5 % of strain is all
    // below, i.e. from 8.1e-3 (the points next to that edge are left out: round-off).
    if (k >= 79 && k <= 81) continue;
    EXPECT_EQ(past_the_peak(real, 100e3, 3e-3, 0.5, 0.005), k > 81) << "strain " << k * 1e-4;
  }
  // A drop that recovers above half the peak within the window does not stop the test.
  real.push_back({0.0121, 60e3});
  EXPECT_FALSE(past_the_peak(real, 100e3, 3e-3, 0.5, 0.005));
}

// Both stresses of a point are forces over the same overlap area; at d = R the
// overlap is R^2 (2 pi/3 - sqrt(3)/2) by hand (two circular segments).
TEST(DirectShear, NormalAndShearStressAreOnTheSameAreaByHand) {
  const double R = 0.012, F = 30.0, N = 40.0, d = R;
  const ShearPoint p = shear_point(d, F, N, R, 1e-4);
  const double area = R * R * (2 * M_PI / 3 - std::sqrt(3.0) / 2);
  EXPECT_NEAR(p.area, area, 1e-18);
  EXPECT_NEAR(p.shear_stress, F / area, 1e-9 * F / area);
  EXPECT_NEAR(p.normal_stress, N / area, 1e-9 * N / area);
  EXPECT_DOUBLE_EQ(p.shear_stress / p.normal_stress, F / N);  // the ratio is the forces'
  // No shear yet: the full section.
  EXPECT_NEAR(shear_point(0, F, N, R, 0).normal_stress, N / (M_PI * R * R), 1e-9);
}

// The peak's normal stress is the mean of the normal stresses over the very
// window whose shear-stress mean is the peak (brute force over every window).
TEST(DirectShear, PeakNormalStressIsTheMeanOverThePeaksWindow) {
  std::vector<double> x, tau, sigma;
  std::uint64_t state = 777;
  auto rnd = [&] { return double((state = state * 6364136223846793005ull + 1) >> 11) * 0x1p-53; };
  for (int i = 0; i <= 30; ++i) x.push_back(i * 1e-4), tau.push_back(rnd()), sigma.push_back(rnd());
  for (int span = 0; span <= 12; ++span) {
    double best = -1, best_sigma = 0;
    for (int i = 0; i + span <= 30; ++i) {
      double st = 0, ss = 0;
      for (int j = i; j <= i + span; ++j) st += tau[std::size_t(j)], ss += sigma[std::size_t(j)];
      if (st / (span + 1) > best) best = st / (span + 1), best_sigma = ss / (span + 1);
    }
    const WindowPeak p = peak_of_window_means(x, tau, span * 1e-4);
    EXPECT_NEAR(p.value, best, 1e-15) << span;
    EXPECT_NEAR(mean_over(sigma, p), best_sigma, 1e-15) << span;
  }
}

// Recorded points sit a step's travel past each recording mark: the window
// must hold the same points whichever side of the mark that jitter puts them.
TEST(DirectShear, WindowedPeakIsBlindToTheRecordingJitter) {
  std::vector<double> x, jitter_up, jitter_down, y;
  for (int i = 0; i <= 20; ++i) {
    x.push_back(i * 2e-4);
    jitter_up.push_back(i * 2e-4 + (i % 3 ? 2e-8 : 0.0));
    jitter_down.push_back(i * 2e-4 - (i % 2 ? 2e-8 : 0.0));
    y.push_back(i < 6 ? 1e4 * i : 6e4 - 1e3 * (i - 6));
  }
  const WindowPeak a = peak_of_window_means(x, y, 1.6e-3);
  const WindowPeak b = peak_of_window_means(jitter_up, y, 1.6e-3);
  const WindowPeak c = peak_of_window_means(jitter_down, y, 1.6e-3);
  EXPECT_EQ(a.last - a.first, 9u);  // 1.6 mm of 0.2 mm points: both ends inside
  EXPECT_EQ(b.first, a.first);
  EXPECT_EQ(b.last, a.last);
  EXPECT_EQ(c.first, a.first);
  EXPECT_EQ(c.last, a.last);
  EXPECT_EQ(a.value, b.value);
  EXPECT_EQ(a.value, c.value);
}

// The UCS is a peak that was passed: the tracker calls a curve failed only
// once a point after its largest falls to (1 - drop) of it, and then keeps
// that first failure (a later, higher peak is the broken specimen re-jamming).
TEST(UnconfinedCompression, PeakCountsOnlyOnceTheStressHasFallenBelowIt) {
  PeakTracker rising;
  rising.floor = 500;  // Pa: the column's weight, twice
  rising.add(1e-4, 24, 0);  // the first grain the platen meets: a blip, then nothing
  rising.add(2e-4, 0, 0);
  EXPECT_FALSE(rising.passed());
  for (int i = 1; i <= 10; ++i) rising.add(i * 1e-3, 1e3 * i, 0);  // still rising at its end
  EXPECT_FALSE(rising.passed());
  PeakTracker plateau = rising;
  plateau.add(0.011, 9.5e3, 0);  // 5 % below: a wobble, not a failure
  EXPECT_FALSE(plateau.passed());
  plateau.add(0.012, 8.9e3, 0);  // 11 % below the 10 kPa peak: the first failure
  EXPECT_TRUE(plateau.passed());
  plateau.add(0.013, 1.2e4, 0);  // re-jamming higher: the UCS stays the first failure
  EXPECT_TRUE(plateau.passed());
  EXPECT_DOUBLE_EQ(plateau.largest, 1e4);
  EXPECT_DOUBLE_EQ(plateau.strain_at_largest, 0.010);
}

// A bonded specimen has failed only once 1 % of its bonds are broken: a fall
// with fewer is the specimen rebounding or its top's grains giving way, and
// the UCS is the largest stress before the fall that broke it. The numbers
// are the shape of a measured curve (the compacted clay's fourth 20 mm
// specimen, 2,446 bonds): 3.1 kPa and back to zero with no bond broken, 7.2
// kPa falling 40 % with 2 broken, then 29.1 kPa and a fall with 49 broken.
TEST(UnconfinedCompression, BondedSpecimenFailsOnlyWithItsBondsBroken) {
  PeakTracker t;
  t.floor = 2.3e3;
  t.bonds_at_start = 2446;
  t.broken_bonds_min = 0.01;  // 24.46 bonds: 25 broken is a failure, 24 is not
  t.add(0.0013, 3.1e3, 2446);
  t.add(0.0016, 0.0, 2446);  // rebound: fell 100 %, no bond broken
  EXPECT_FALSE(t.passed());
  t.add(0.0038, 7.2e3, 2446);
  t.add(0.0040, 4.3e3, 2444);  // the top's grains: 40 % down, 2 broken
  EXPECT_FALSE(t.passed());
  t.add(0.0059, 29.1e3, 2425);
  t.add(0.0061, 27.0e3, 2422);  // 7 % down: not yet a fall
  EXPECT_FALSE(t.passed());
  t.add(0.0062, 26.1e3, 2422);  // 10.3 % down with 24 broken: one bond short
  EXPECT_FALSE(t.passed());
  t.add(0.0063, 18.9e3, 2397);  // 49 broken
  EXPECT_TRUE(t.passed());
  EXPECT_DOUBLE_EQ(t.largest, 29.1e3);
  EXPECT_DOUBLE_EQ(t.strain_at_largest, 0.0059);
  // The same curve read without the bonds (the old rule) stops at the rebound.
  PeakTracker unbonded;
  unbonded.floor = 2.3e3;
  unbonded.add(0.0013, 3.1e3, 0);
  unbonded.add(0.0016, 0.0, 0);
  EXPECT_TRUE(unbonded.passed());
  EXPECT_DOUBLE_EQ(unbonded.largest, 3.1e3);
}

// A specimen that falls apart with few bonds broken has failed all the same:
// the shape of a measured curve (a weak-tensile clay specimen, 2,400 bonds:
// 10.8 kPa at 0.20 % strain, then nothing carried for 0.5 % of strain with
// 17 bonds broken). The tracker alone does not call it failed (0.7 % < 1 %);
// the stop below half the peak does (passed_or_fell_apart, which
// run_unconfined_compression reports as peak_passed), with the tracker's
// largest stress as its UCS.
TEST(UnconfinedCompression, SpecimenThatFallsApartHasFailed) {
  PeakTracker t;
  t.floor = 1.7e3;
  t.bonds_at_start = 2400;
  std::vector<CompressionPoint> curve;
  for (int k = 0; k <= 20; ++k) curve.push_back({k * 1e-4, 10.8e3 * k / 20.0, 2400 - k / 4u});
  for (int k = 21; k <= 80; ++k) curve.push_back({k * 1e-4, k % 7 ? 0.0 : 600.0, 2383});
  for (const auto& p : curve) t.add(p.strain, p.stress, p.bonds);
  EXPECT_FALSE(t.passed());
  EXPECT_DOUBLE_EQ(t.largest, 10.8e3);
  EXPECT_GT(t.largest, t.floor);
  // Below half of 10.8 kPa from 2.1e-3 on, past the peak once 0.5 % of strain lies there.
  const bool stopped = past_the_peak(curve, t.largest, t.strain_at_largest, 0.5, 0.005);
  EXPECT_TRUE(stopped);
  EXPECT_TRUE(t.passed_or_fell_apart(stopped));
  EXPECT_FALSE(t.passed_or_fell_apart(false));  // still carrying: no UCS yet
  // The same stop after a seating blip below the floor is no failure.
  PeakTracker blip;
  blip.floor = 1.7e3;
  blip.bonds_at_start = 2400;
  blip.add(9e-4, 1.2e3, 2400);
  blip.add(1e-3, 0.0, 2400);
  EXPECT_FALSE(blip.passed_or_fell_apart(true));
}

// A test stopped before the bonded specimen fails is extended to max_strain
// and then reports its peak as passed; without room to extend it says it has
// no strength, rather than reporting the last stress as the UCS.
TEST(UnconfinedCompression, CurveStillRisingIsExtendedOrHasNoStrength) {
  SpecimenReport rep;
  World w = make_specimen(small_spec(0.012, 0.016, 5), rep);
  w.materials[0].cohesion = 120e3;
  w.materials[0].tensile_strength = 120e3;
  w.prepare();
  CompressionSpec cs;
  cs.platen_velocity = 0.02;
  cs.final_strain = 0.001;  // the peak comes at ~0.2-0.5 %: stops on the rise
  cs.max_strain = cs.final_strain;  // no room to extend
  const CompressionResult cut = run_unconfined_compression(w, 0.012, cs);
  EXPECT_FALSE(cut.peak_passed);
  cs.max_strain = 0.05;  // room: extended until the stress falls 10 % below its largest
  const CompressionResult extended = run_unconfined_compression(w, 0.012, cs);
  ASSERT_TRUE(extended.peak_passed);
  EXPECT_GT(extended.curve.back().strain, cs.final_strain);
  EXPECT_GT(extended.strain_at_peak, cs.final_strain);
  bool fell = false;  // some point after the peak lies 10 % below it
  for (const auto& p : extended.curve)
    fell = fell || (p.strain > extended.strain_at_peak && p.stress <= 0.9 * extended.ucs);
  EXPECT_TRUE(fell);
  // Same specimen, same loading: the cut curve is the start of the extended
  // one point for point, and the strength lies beyond what the cut run saw.
  for (std::size_t i = 0; i + 1 < cut.curve.size(); ++i)
    EXPECT_EQ(cut.curve[i].stress, extended.curve[i].stress) << i;
  EXPECT_GT(extended.ucs, cut.ucs);
}
