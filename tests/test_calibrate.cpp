// terron calibrate: bad files refused before anything runs, and an end-to-end
// calibration on tiny specimens (monotone relations, inversion, verification
// within its looser tolerance, a resumed run that reruns nothing).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "calibrate/calibrate.hpp"
#include "calibrate/calibration_file.hpp"
#include "core/error.hpp"

namespace fs = std::filesystem;
using namespace terron;

namespace {

// A tiny calibration: 2 micro-frictions x 2 pressures, 2 micro-cohesions,
// specimens of a few hundred grains. Its targets lie inside what this grid
// gives (measured: see the end-to-end test).
std::string tiny_calibration(const std::string& target_phi = "18.0",
                             const std::string& target_c = "16e3") {
  return R"(calibrate = "tiny"
seed = 2
[target]
friction_angle_deg = )" +
         target_phi + R"(
cohesion = )" +
         target_c +
         R"(
youngs_modulus = 53.9e6
[contact]
cohesion = "bond"
[[materials]]
name = "soil"
density = 2650.0
youngs_modulus = 53.9e6
poisson_ratio = 0.28
friction_angle_deg = 6.4
damping_normal = 0.3
damping_tangential = 0.3
[[materials]]
name = "steel"
density = 7850.0
youngs_modulus = 210e9
poisson_ratio = 0.3
friction_angle_deg = 15.3
[sweep]
micro_friction_deg = [3.0, 15.0]
normal_pressures = [30e3, 90e3]
micro_cohesion = [40e3, 120e3]
[shear_specimen]
soil = "soil"
wall = "steel"
diameter = 0.020
height = 0.014
radius_min = 1.0e-3
radius_max = 1.5e-3
local_damping = 0.4
[compression_specimen]
soil = "soil"
wall = "steel"
diameter = 0.014
height = 0.024
radius_min = 1.0e-3
radius_max = 1.5e-3
local_damping = 0.4
[direct_shear]
shear_velocity = 0.02
shear_distance = 0.002
[unconfined_compression]
platen_velocity = 0.02
final_strain = 0.03
[verification]
friction_tolerance_deg = 2.0
cohesion_tolerance = 0.15
max_iterations = 3
)";
}

class CalibrationFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("terron_cal_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& text) {
    const std::string p = (dir_ / "cal.toml").string();
    std::ofstream(p) << text;
    return p;
  }
  // The message of the refusal, or "" when the file was accepted.
  std::string refusal(const std::string& text) {
    try {
      read_calibration_file(write(text));
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST_F(CalibrationFile, ValidFileIsAccepted) {
  EXPECT_EQ(refusal(tiny_calibration()), "");
  const CalibrationSpec s = read_calibration_file(write(tiny_calibration()));
  EXPECT_EQ(s.micro_friction_deg.size(), 2u);
  EXPECT_DOUBLE_EQ(s.shear_micro_cohesion, 120e3);  // the middle of the grid (index n/2)
  // Specimens are bonded at the largest swept strength.
  EXPECT_DOUBLE_EQ(s.shear_specimen.soil.tensile_strength, 120e3);
}

TEST_F(CalibrationFile, EmptyGridIsRefusedNamingTheKey) {
  const std::string m =
      refusal(replace(tiny_calibration(), "micro_cohesion = [40e3, 120e3]", "micro_cohesion = []"));
  EXPECT_NE(m.find("micro_cohesion"), std::string::npos) << m;
  EXPECT_NE(m.find("non-empty array"), std::string::npos) << m;
  EXPECT_NE(m.find("cal.toml:"), std::string::npos) << m;
}

TEST_F(CalibrationFile, OneNormalPressureIsRefused) {
  const std::string m = refusal(
      replace(tiny_calibration(), "normal_pressures = [30e3, 90e3]", "normal_pressures = [30e3]"));
  EXPECT_NE(m.find("normal_pressures"), std::string::npos) << m;
  EXPECT_NE(m.find("Mohr-Coulomb"), std::string::npos) << m;
  EXPECT_NE(m.find("at least 2"), std::string::npos) << m;
}

TEST_F(CalibrationFile, RepeatedValuesDoNotCountAsAGrid) {
  const std::string m = refusal(replace(tiny_calibration(), "micro_friction_deg = [3.0, 15.0]",
                                        "micro_friction_deg = [3.0, 3.0]"));
  EXPECT_NE(m.find("micro_friction_deg"), std::string::npos) << m;
}

TEST_F(CalibrationFile, TargetBelowTheSweptFrictionIsRefused) {
  const std::string m = refusal(tiny_calibration("2.0"));
  EXPECT_NE(m.find("friction_angle_deg"), std::string::npos) << m;
  EXPECT_NE(m.find("smallest swept micro-friction"), std::string::npos) << m;
}

TEST_F(CalibrationFile, MissingSoilPropertyIsRefused) {
  // The target's cohesion is what the calibration is for.
  const std::string m = refusal(replace(tiny_calibration(), "cohesion = 16e3\n", ""));
  EXPECT_NE(m.find("cohesion"), std::string::npos) << m;
  EXPECT_NE(m.find("[target]"), std::string::npos) << m;
  // A specimen naming a material that does not exist.
  const std::string m2 = refusal(replace(tiny_calibration(), "[shear_specimen]\nsoil = \"soil\"",
                                         "[shear_specimen]\nsoil = \"clay\""));
  EXPECT_NE(m2.find("no [[materials]] entry"), std::string::npos) << m2;
}

TEST_F(CalibrationFile, PhysicallyInvalidValuesAreRefused) {
  EXPECT_NE(refusal(tiny_calibration("75")).find("0 < phi < 60"), std::string::npos);
  EXPECT_NE(refusal(tiny_calibration("18", "-5")).find("must be > 0"), std::string::npos);
  EXPECT_NE(refusal(replace(tiny_calibration(), "poisson_ratio = 0.28", "poisson_ratio = 0.6"))
                .find("poisson_ratio"),
            std::string::npos);
  EXPECT_NE(refusal(tiny_calibration() + "mystery_key = 1\n").find("mystery_key"),
            std::string::npos);
}
