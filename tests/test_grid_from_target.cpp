// The grids a calibration file may leave out, made from its target
// (src/calibrate/grid_from_target.hpp): the rule by hand, and against the
// calibrations that were measured.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "calibrate/calibration_file.hpp"
#include "calibrate/grid_from_target.hpp"
#include "core/error.hpp"
#include "scenario_text.hpp"

using namespace terron;

namespace {

// The rule's phi and c relations (grid_from_target.hpp), written out again.
double phi_of(double c_mu, double t) { return 30.09 - 4.18 * t / c_mu; }
double c_of(double c_mu, double t) { return 0.0382 * c_mu + 0.0704 * t; }

}  // namespace

// Table 1 (phi 22.2 deg, c 72.6 kPa) by hand: t / c_mu = (30.09 - 22.2) / 4.18
// = 1.8876; c_mu = 72,600 / (0.0382 + 0.0704 x 1.8876) = 424.0 kPa; t = 800 kPa.
// The grid's centre then gives the target back through both relations, within
// what rounding to 1 kPa moves them: c_mu by 0.5 kPa and t by 0.5 + 1.89 x 0.5
// kPa, so c by at most 0.0382 x 500 + 0.0704 x 1,444 = 121 Pa.
TEST(GridFromTarget, TheCentreSolvesBothRelationsForTheTarget) {
  const BondGridFromTarget g = bond_grid_from_target(22.2, 72.6e3);
  EXPECT_NEAR(g.tensile_to_cohesion, (30.09 - 22.2) / 4.18, 1e-12);
  ASSERT_EQ(g.micro_cohesion.size(), 3u);
  ASSERT_EQ(g.tensile_strength.size(), 3u);
  EXPECT_EQ(g.micro_cohesion[1], 424e3);
  EXPECT_EQ(g.tensile_strength[1], 800e3);
  EXPECT_EQ(g.micro_cohesion[0], 360e3);    // 0.85 x 424 = 360.4
  EXPECT_EQ(g.micro_cohesion[2], 488e3);    // 1.15 x 424 = 487.6
  EXPECT_EQ(g.tensile_strength[0], 624e3);  // 0.78 x 800
  EXPECT_EQ(g.tensile_strength[2], 976e3);  // 1.22 x 800
  EXPECT_NEAR(phi_of(g.micro_cohesion[1], g.tensile_strength[1]), 22.2, 0.01);
  EXPECT_NEAR(c_of(g.micro_cohesion[1], g.tensile_strength[1]), 72.6e3, 121.0);
  ASSERT_EQ(g.micro_friction_deg.size(), 1u);  // 22.2 deg is within the bonds' reach
  EXPECT_EQ(g.micro_friction_deg[0], 0.1);
}

// Outside the measured ratios the ratio stops at their ends (0.75 and 3.9),
// and c_mu still gives c at that ratio. Above 26.955 deg (the bonds' reach at
// t / c_mu 0.75: 30.09 - 4.18 x 0.75) a second phi_mu comes in: where unbonded grains alone give
// the target, (phi - 20.8) / 0.80, rounded to 1 deg and kept within 4-30 deg; below
// the measured c (40 kPa) it comes in whatever phi.
TEST(GridFromTarget, BeyondTheMeasuredRatiosPhiMuComesIn) {
  const BondGridFromTarget low_c = bond_grid_from_target(28.2, 13.4e3);  // the compacted clay
  EXPECT_EQ(low_c.tensile_to_cohesion, 0.75);
  EXPECT_EQ(low_c.micro_cohesion[1], 147e3);    // 13,400 / 0.0910 = 147.3 kPa
  EXPECT_EQ(low_c.tensile_strength[1], 110e3);  // 0.75 x 147 = 110.25 kPa
  ASSERT_EQ(low_c.micro_friction_deg.size(), 2u);
  EXPECT_EQ(low_c.micro_friction_deg[1], 9.0);  // (28.2 - 20.8) / 0.8 = 9.25
  EXPECT_EQ(bond_grid_from_target(60.0, 50e3).micro_friction_deg[1], 30.0);
  // Below the measured c (40 kPa) phi_mu comes in whatever phi, at least 4 deg.
  EXPECT_EQ(bond_grid_from_target(22.2, 39e3).micro_friction_deg.size(), 2u);
  EXPECT_EQ(bond_grid_from_target(15.0, 10e3).micro_friction_deg[1], 4.0);
  EXPECT_EQ(bond_grid_from_target(22.2, 40e3).micro_friction_deg.size(), 1u);
  EXPECT_EQ(bond_grid_from_target(26.9, 50e3).micro_friction_deg.size(), 1u);  // reach 26.955
  EXPECT_EQ(bond_grid_from_target(27.0, 50e3).micro_friction_deg.size(), 2u);
  const BondGridFromTarget soft = bond_grid_from_target(12.0, 50e3);
  EXPECT_EQ(soft.tensile_to_cohesion, 3.9);
  EXPECT_NEAR(c_of(soft.micro_cohesion[1], soft.tensile_strength[1]), 50e3, 300.0);
}

// Measured against the rule: the bonds eight calibrations delivered (five Table
// 1 seed sets, whose c_mu and t lie within those of seed sets 1, 201, 301 and
// 401; the loam; the clay; the compacted clay, verified: BENCHMARKS.md, "Seed
// sets 4 and 5", "A loam and a clay", "Grids from the target") lie within one grid step of the box
// the rule makes for their targets, so the sweep's growth (one step per axis,
// extend_towards_target) reaches them. Of these, only Table 1's seed sets 301 and 401 and the loam
// fed the fit; the clay (at contacts of 68.9 MPa), the compacted clay and seed sets 1, 101, 201 did
// not.
TEST(GridFromTarget, TheCalibratedBondsLieWithinOneStepOfTheRulesBox) {
  struct Calibrated {
    const char* soil;
    double phi_deg, c_pa, c_mu, t;
  };
  const Calibrated delivered[] = {
      {"Table 1, seed set 1 (the lowest c_mu)", 22.2, 72.6e3, 317.6e3, 1014.8e3},
      {"Table 1, seed set 201 (the highest c_mu)", 22.2, 72.6e3, 374.2e3, 841.5e3},
      {"Table 1, seed 301 (t at its grid's edge)", 22.2, 72.6e3, 341.8e3, 1100e3},
      {"Table 1, seed 401", 22.2, 72.6e3, 341.9e3, 916.2e3},
      {"the loam", 32.5, 68.31e3, 680e3, 567.8e3},
      {"the clay", 20.0, 68.95e3, 374.9e3, 972.6e3},
      {"the compacted clay (below the fit's c range)", 28.2, 13.4e3, 146.4e3, 110.7e3},
  };
  for (const Calibrated& d : delivered) {
    const BondGridFromTarget g = bond_grid_from_target(d.phi_deg, d.c_pa);
    const double c_step = g.micro_cohesion[1] - g.micro_cohesion[0];
    const double t_step = g.tensile_strength[1] - g.tensile_strength[0];
    EXPECT_GE(d.c_mu, g.micro_cohesion.front() - c_step) << d.soil;
    EXPECT_LE(d.c_mu, g.micro_cohesion.back() + c_step) << d.soil;
    EXPECT_GE(d.t, g.tensile_strength.front() - t_step) << d.soil;
    EXPECT_LE(d.t, g.tensile_strength.back() + t_step) << d.soil;
  }
}

class GridFromTargetFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("terron_grid_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& text) {
    const std::string p = (dir_ / "cal.toml").string();
    std::ofstream(p) << text;
    return p;
  }
  std::filesystem::path dir_;
};

// A bonded file without micro_cohesion and tensile_strength takes the rule's
// grids on the direct-shear route; with its own phi_mu grid it keeps that one.
TEST_F(GridFromTargetFile, ABondedFileWithoutGridsGetsTheRulesOnTheDirectShearRoute) {
  terron::testing::TinyCalibration t;
  t.sweep = "normal_pressures = [30e3, 90e3]\n";
  const CalibrationSpec s = read_calibration_file(write(t.text()));
  const BondGridFromTarget g = bond_grid_from_target(37.0, 15e3);
  EXPECT_TRUE(s.bond_grids_from_target);
  EXPECT_TRUE(s.micro_friction_from_target);
  EXPECT_TRUE(s.cohesion_from_shear());
  EXPECT_EQ(s.micro_cohesion, g.micro_cohesion);
  EXPECT_EQ(s.tensile_strengths, g.tensile_strength);
  EXPECT_EQ(s.micro_friction_deg, g.micro_friction_deg);
  EXPECT_NE(describe_calibration(s).find("bond grids           from the target"),
            std::string::npos);
  t.sweep = "micro_friction_deg = [5.0]\nnormal_pressures = [30e3, 90e3]\n";
  const CalibrationSpec own = read_calibration_file(write(t.text()));
  EXPECT_FALSE(own.micro_friction_from_target);
  EXPECT_EQ(own.micro_friction_deg, std::vector<double>{5.0});
}

// The rule is for the direct-shear route: asking for the compression route, or
// for its keys, without the grids is refused, naming the key.
TEST_F(GridFromTargetFile, TheCompressionRouteWithoutGridsIsRefused) {
  terron::testing::TinyCalibration t;
  for (const char* extra : {"cohesion_from = \"compression\"\n", "shear_micro_cohesion = 1e5\n",
                            "tensile_to_cohesion = 2.0\n"}) {
    t.sweep = std::string("normal_pressures = [30e3, 90e3]\n") + extra;
    const std::string key = std::string(extra).substr(0, std::string(extra).find(' '));
    try {
      read_calibration_file(write(t.text()));
      ADD_FAILURE() << extra << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

// The rules in words (calibration.json's settings) come from the same constants.
TEST(GridFromTarget, TheRulesInWordsCarryTheirConstants) {
  EXPECT_EQ(bond_grid_rule_text(),
            "from the target (the file gave none): t / c_mu from phi = 30.09 - 4.18 t / c_mu "
            "(within 0.75-3.9), c_mu from c = 0.0382 c_mu + 0.0704 t; 0.85, 1, 1.15 c_mu by "
            "0.78, 1, 1.22 t");
  EXPECT_EQ(friction_grid_rule_text(false),
            "from the target (the file gave none): 0.1 deg, and the phi_mu of phi = 20.8 + 0.8 "
            "phi_mu above 26.955 deg or below c 40 kPa");
  EXPECT_EQ(friction_grid_rule_text(true),
            "from the target (the file gave none): half, once and twice the phi_mu of phi = "
            "20.8 + 0.8 phi_mu");
}
