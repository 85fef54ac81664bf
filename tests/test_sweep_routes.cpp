// The sweep's fits on both cohesion routes (src/calibrate/sweep_stage.hpp):
// synthetic lab results made from planted micro-macro relations, so the fits
// and the inversion must give the planted numbers back (a closed form), and
// the file reader's rules for the route.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "calibrate/calibration_file.hpp"
#include "calibrate/shear_route.hpp"
#include "calibrate/sweep_stage.hpp"
#include "core/error.hpp"
#include "scenario_text.hpp"

namespace terron {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Planted: phi = 15 + 2 phi_mu [deg]; c = c0 + (a phi_mu^2 + b) c_mu.
struct Planted {
  double phi0 = 15, dphi = 2, c0 = -20e3, a = 0.002, b = 0.1;
  double phi(double phi_mu) const { return phi0 + dphi * phi_mu; }
  double c(double phi_mu, double c_mu) const { return c0 + (a * phi_mu * phi_mu + b) * c_mu; }
};

CalibrationSpec spec_for(CohesionTest route) {
  CalibrationSpec s;
  s.path = "synthetic";
  s.cohesion_test = route;
  s.micro_friction_deg = {0.5, 2.0, 6.0};
  s.micro_cohesion = {0.4e6, 0.8e6, 1.2e6};
  s.normal_pressures = {30e3, 60e3, 90e3};
  return s;
}

// One direct shear envelope's results exactly on tau = c + sigma tan(phi),
// each peak's normal stress 10 % above its nominal pressure (as measured).
std::vector<LabCaseResult> envelope(const CalibrationSpec& s, double phi_deg, double c) {
  std::vector<LabCaseResult> out;
  for (double p : s.normal_pressures) {
    LabCaseResult r;
    r.normal_stress_at_peak = 1.1 * p;
    r.peak = c + r.normal_stress_at_peak * std::tan(phi_deg * kDeg);
    out.push_back(r);
  }
  return out;
}

TEST(SweepRoutes, DirectShearRouteRecoversThePlantedRelationsAndInverts) {
  const CalibrationSpec s = spec_for(CohesionTest::direct_shear);
  const Planted pl;
  SweepResults sw;
  for (double f : s.micro_friction_deg)
    for (double c : s.micro_cohesion) {
      sw.shear.push_back(envelope(s, pl.phi(f), pl.c(f, c)));
      sw.shear_phi_mu.push_back(f), sw.shear_c_mu.push_back(c);
    }
  const SweepFits fits = fit_sweep(s, sw, 50e6);
  ASSERT_EQ(fits.envelopes.size(), 9u);
  EXPECT_NEAR(fits.relations.phi_of_phimu.intercept, pl.phi0, 1e-9);
  EXPECT_NEAR(fits.relations.phi_of_phimu.slope, pl.dphi, 1e-9);
  EXPECT_NEAR(fits.relations.slope_of_phimu.a, pl.a, 1e-12);
  EXPECT_NEAR(fits.relations.slope_of_phimu.b, pl.b, 1e-12);
  EXPECT_NEAR(fits.relations.cohesion_intercept_pa, pl.c0, 1e-6);
  EXPECT_NEAR(fits.macro_cohesion[1][2], pl.c(2.0, 1.2e6), 1e-6);
  // The target made forward from phi_mu 3 deg, c_mu 0.9 MPa comes back.
  const Inversion inv = invert(fits.relations, pl.phi(3.0), pl.c(3.0, 0.9e6));
  EXPECT_NEAR(inv.phi_mu_deg, 3.0, 1e-9);
  EXPECT_NEAR(inv.c_mu_pa, 0.9e6, 1e-3);
  EXPECT_FALSE(inv.extrapolated);
}

TEST(SweepRoutes, FrictionPlaneRecoversAPlantedPlaneAndRefusesALine) {
  std::vector<double> f, c, phi;
  for (double x : {0.5, 2.0, 6.0})
    for (double y : {0.4e6, 0.8e6}) f.push_back(x), c.push_back(y), phi.push_back(12 + 1.5 * x + 3e-5 * y);
  const FrictionPlane p = fit_friction_plane(f, c, phi);
  EXPECT_NEAR(p.intercept, 12, 1e-9);
  EXPECT_NEAR(p.per_phi_mu, 1.5, 1e-11);
  EXPECT_NEAR(p.per_c_mu, 3e-5, 1e-15);
  EXPECT_NEAR(p.r2, 1.0, 1e-12);
  // All at one c_mu: the plane's c_mu slope is undefined.
  EXPECT_THROW(fit_friction_plane({0.5, 1, 2, 3}, {1e6, 1e6, 1e6, 1e6}, {1, 2, 3, 4}),
               std::invalid_argument);
  EXPECT_THROW(fit_friction_plane({0.5, 1, 2}, {1e6, 2e6, 1e6}, {1, 2, 3}), std::invalid_argument);
}

// The relations of the planted model, with the box 0.5-6 deg x 0.4-1.2 MPa.
CalibrationRelations planted_relations(const Planted& pl) {
  CalibrationRelations rel;
  rel.slope_of_phimu.a = pl.a, rel.slope_of_phimu.b = pl.b;
  rel.cohesion_intercept_pa = pl.c0;
  rel.phimu_min = 0.5, rel.phimu_max = 6.0, rel.cmu_min = 0.4e6, rel.cmu_max = 1.2e6;
  return rel;
}

TEST(SweepRoutes, ClosestInversionSolvesAReachableTargetExactly) {
  const Planted pl;
  FrictionPlane plane;
  plane.intercept = 10, plane.per_phi_mu = 2, plane.per_c_mu = 5e-6;  // phi rises with c_mu too
  const CalibrationRelations rel = planted_relations(pl);
  // Forward from (3 deg, 0.9 MPa): phi = 10 + 6 + 4.5 = 20.5, c = -20e3 + 0.118 * 0.9e6.
  const double c_t = pl.c(3.0, 0.9e6);
  const ClosestInversion r = invert_closest(plane, rel, 20.5, c_t, 1.0, 0.05 * c_t, false);
  EXPECT_TRUE(r.reachable) << r.note;
  EXPECT_NEAR(r.inversion.phi_mu_deg, 3.0, 2e-3);
  EXPECT_NEAR(r.inversion.c_mu_pa, 0.9e6, 2e3);
  EXPECT_LT(r.miss_in_tolerances, 0.01);  // the search resolves far below the 0.1 rule
  // Offsets shift the target: a run 2 deg above the plane asks 2 deg less of it.
  const ClosestInversion o = invert_closest(plane, rel, 22.5, c_t, 1.0, 0.05 * c_t, false, 2.0);
  EXPECT_NEAR(o.inversion.phi_mu_deg, 3.0, 2e-3);
  EXPECT_NEAR(o.phi_predicted_deg, 22.5, 0.01);
}

TEST(SweepRoutes, ClosestInversionStaysInTheBoxAndSaysWhatIsOutOfReach) {
  const Planted pl;
  FrictionPlane plane;
  plane.intercept = 30, plane.per_phi_mu = 1, plane.per_c_mu = 0;  // phi >= 30.5 in the box
  const CalibrationRelations rel = planted_relations(pl);
  const double c_t = pl.c(3.0, 0.9e6);
  const ClosestInversion r = invert_closest(plane, rel, 22.2, c_t, 1.0, 0.05 * c_t, false);
  EXPECT_FALSE(r.reachable);
  EXPECT_FALSE(r.inversion.extrapolated);
  // Closed form: phi_mu at the box's low end, c_mu giving c exactly there.
  EXPECT_NEAR(r.inversion.phi_mu_deg, 0.5, 1e-9);
  EXPECT_NEAR(r.inversion.c_mu_pa, (c_t - pl.c0) / (pl.a * 0.25 + pl.b), 2e3);
  EXPECT_NEAR(r.miss_in_tolerances, 30.5 - 22.2, 1e-6);
  EXPECT_NE(r.note.find("closest: phi 30.5"), std::string::npos) << r.note;
}

TEST(SweepRoutes, CompressionRouteTakesCohesionFromTheUcsThroughMohrCoulomb) {
  const CalibrationSpec s = spec_for(CohesionTest::compression);
  const Planted pl;
  SweepResults sw;
  for (double f : s.micro_friction_deg) {
    sw.shear.push_back(envelope(s, pl.phi(f), 0.0));
    sw.shear_phi_mu.push_back(f), sw.shear_c_mu.push_back(0.0);
    std::vector<LabCaseResult> comp;
    for (double c : s.micro_cohesion) {
      LabCaseResult r;
      r.peak = ucs_from_cohesion(pl.c(f, c), pl.phi(f));  // the circle touching the envelope
      comp.push_back(r);
    }
    sw.compression.push_back(comp);
  }
  const SweepFits fits = fit_sweep(s, sw, 50e6);
  ASSERT_EQ(fits.envelopes.size(), 3u);
  EXPECT_NEAR(fits.relations.slope_of_phimu.a, pl.a, 1e-12);
  EXPECT_NEAR(fits.relations.slope_of_phimu.b, pl.b, 1e-12);
  EXPECT_NEAR(fits.relations.cohesion_intercept_pa, pl.c0, 1e-6);
}

class RouteFile : public ::testing::Test {
 protected:
  std::string write(const std::string& extra_sweep, const std::string& extra_verification = "") {
    const std::string path = (std::filesystem::path(::testing::TempDir()) / "route.toml").string();
    terron::testing::TinyCalibration t;
    t.name = "route";
    t.target = "friction_angle_deg = 22.2\ncohesion = 72.6e3\n";
    t.sweep_extra = extra_sweep;
    t.sweep = "micro_friction_deg = [0.5, 3.0]\nnormal_pressures = [30e3, 90e3]\n"
              "micro_cohesion = [0.4e6, 0.8e6]\n";
    t.verification += extra_verification;
    std::ofstream(path) << t.text();
    return path;
  }
  std::string error_of(const std::string& path) {
    try {
      read_calibration_file(path);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(RouteFile, DirectShearRouteShearsEverySweptCohesion) {
  const CalibrationSpec s = read_calibration_file(write("cohesion_from = \"direct_shear\"\n"));
  EXPECT_TRUE(s.cohesion_from_shear());
  EXPECT_TRUE(s.verify_shear_with_inverted_cohesion);
  EXPECT_EQ(s.shear_envelopes_per_friction(), 2u);
  const std::string d = describe_calibration(s);
  EXPECT_NE(d.find("8 in the sweep"), std::string::npos) << d;  // 2 x 2 envelopes x 2 pressures
}

TEST_F(RouteFile, RouteKeysAreCheckedWithTheValueAndWhatIsAllowed) {
  std::string e = error_of(write("cohesion_from = \"ucs\"\n"));
  EXPECT_NE(e.find("cohesion_from"), std::string::npos) << e;
  EXPECT_NE(e.find("\"ucs\""), std::string::npos) << e;
  EXPECT_NE(e.find("direct_shear"), std::string::npos) << e;
  e = error_of(write("cohesion_from = \"direct_shear\"\nshear_micro_cohesion = 0.0\n"));
  EXPECT_NE(e.find("shear_micro_cohesion"), std::string::npos) << e;
  e = error_of(write("cohesion_from = \"direct_shear\"\n", "shear_with_inverted_cohesion = true\n"));
  EXPECT_NE(e.find("shear_with_inverted_cohesion"), std::string::npos) << e;
}

// fidelity = "paper": the paper's specimens (70 x 60 mm of 1.0-1.5 mm grains
// sheared 20 mm; 50 x 100 mm of 1.5-2.0 mm grains), whatever the file's
// other settings; a size or grain key given as well is refused by name.
TEST_F(RouteFile, PaperFidelityRunsThePapersSpecimensAndRefusesASizeGivenToo) {
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "paper.toml").string();
  terron::testing::TinyCalibration t;
  t.shear_specimen = "soil = \"soil\"\nwall = \"steel\"\nlocal_damping = 0.4\n";
  t.compression_specimen = t.shear_specimen;
  t.direct_shear = "shear_velocity = 0.02\n";
  std::ofstream(path) << "fidelity = \"paper\"\n" << t.text();
  const CalibrationSpec s = read_calibration_file(path);
  EXPECT_EQ(s.fidelity, Fidelity::paper);
  EXPECT_DOUBLE_EQ(s.shear_specimen.diameter, 0.070);
  EXPECT_DOUBLE_EQ(s.shear_specimen.height, 0.060);
  EXPECT_DOUBLE_EQ(s.shear_specimen.radius_min, 1.0e-3);
  EXPECT_DOUBLE_EQ(s.shear_specimen.radius_max, 1.5e-3);
  EXPECT_DOUBLE_EQ(s.compression_specimen.diameter, 0.050);
  EXPECT_DOUBLE_EQ(s.compression_specimen.height, 0.100);
  EXPECT_DOUBLE_EQ(s.compression_specimen.radius_min, 1.5e-3);
  EXPECT_DOUBLE_EQ(s.compression_specimen.radius_max, 2.0e-3);
  EXPECT_DOUBLE_EQ(s.shear.shear_distance, 0.020);
  EXPECT_DOUBLE_EQ(s.shear.shear_velocity, 0.02);  // the file's own settings stay
  EXPECT_NE(describe_calibration(s).find("the paper's"), std::string::npos);

  // The tiny file as it is (sizes given) under fidelity = "paper": refused by key.
  std::ofstream(path) << "fidelity = \"paper\"\n" << terron::testing::TinyCalibration().text();
  std::string e = error_of(path);
  EXPECT_NE(e.find("diameter"), std::string::npos) << e;
  EXPECT_NE(e.find("fidelity"), std::string::npos) << e;
  t.direct_shear = "shear_distance = 0.004\n";
  std::ofstream(path) << "fidelity = \"paper\"\n" << t.text();
  e = error_of(path);
  EXPECT_NE(e.find("shear_distance"), std::string::npos) << e;
  std::ofstream(path) << "fidelity = \"lab\"\n" << terron::testing::TinyCalibration().text();
  e = error_of(path);
  EXPECT_NE(e.find("\"lab\""), std::string::npos) << e;
  EXPECT_NE(e.find("\"paper\""), std::string::npos) << e;
  // The default is the file's specimens.
  std::ofstream(path) << terron::testing::TinyCalibration().text();
  EXPECT_EQ(read_calibration_file(path).fidelity, Fidelity::file);
  EXPECT_DOUBLE_EQ(read_calibration_file(path).shear_specimen.diameter, 0.020);
}

// A specimen table's deposition_friction_deg is how its grains settle (the
// packing); left out, they settle at the soil material's friction.
TEST_F(RouteFile, SpecimensSettleAtTheirTablesDepositionFriction) {
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "dep.toml").string();
  terron::testing::TinyCalibration t;
  std::ofstream(path) << t.text();
  const CalibrationSpec plain = read_calibration_file(path);
  EXPECT_EQ(plain.shear_specimen.deposition_friction_deg, -1.0);
  EXPECT_DOUBLE_EQ(deposition_friction_deg(plain.shear_specimen),
                   plain.shear_specimen.soil.friction_angle_deg);
  t.shear_specimen += "deposition_friction_deg = 0.1\n";
  std::ofstream(path) << t.text();
  EXPECT_DOUBLE_EQ(deposition_friction_deg(read_calibration_file(path).shear_specimen), 0.1);
  t.compression_specimen += "deposition_friction_deg = 75\n";
  std::ofstream(path) << t.text();
  const std::string e = error_of(path);
  EXPECT_NE(e.find("deposition_friction_deg"), std::string::npos) << e;
  EXPECT_NE(e.find("0 <= phi < 60"), std::string::npos) << e;
}

}  // namespace
}  // namespace terron
