// terron calibrate: bad files refused before anything runs, and an end-to-end
// calibration on tiny specimens (monotone relations, inversion, verification
// within its looser tolerance, a resumed run that reruns nothing).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "calibrate/calibrate.hpp"
#include "calibrate/calibration_file.hpp"
#include "calibrate/calibration_report.hpp"
#include "calibrate/lab_cases.hpp"
#include "calibrate/verification_stage.hpp"
#include "core/error.hpp"
#include "lab/specimen_cache.hpp"
#include "scenario_text.hpp"

namespace fs = std::filesystem;
using namespace terron;

namespace {

// A tiny calibration: 2 micro-frictions x 2 pressures, 2 micro-cohesions,
// specimens of a few hundred grains. Its targets lie inside what this grid
// gives (measured: phi = 31.1 + 0.39 phi_mu on the peaks' own normal stress
// since the servo pays for the dashpots, 29.0 + 0.78 phi_mu before; c/c_mu =
// 0.033-0.040 from the first-failure UCS, c0 about -6 kPa).
std::string tiny_calibration(const std::string& target_phi = "34.0",
                             const std::string& target_c = "15e3") {
  terron::testing::TinyCalibration t;
  t.target = "friction_angle_deg = " + target_phi + "\ncohesion = " + target_c +
             "\nyoungs_modulus = 53.9e6\n";
  return t.text();
}

class CalibrationFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("terron_cal_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& text) {
    const std::string p = (dir_ / "cal.toml").string();
    std::ofstream(p) << text;
    return p;
  }
  // Runs the calibration `file` into out/<name> and reads its calibration.json;
  // rc is the run's exit status.
  nlohmann::json run_and_read(const std::string& file, const std::string& name, int& rc) {
    CalibrateOptions o;
    o.run.output_dir = (dir_ / "out" / name).string();
    o.run.quiet = true;
    rc = run_calibration_file(file, o);
    std::ifstream in(dir_ / "out" / name / "calibration.json");
    EXPECT_TRUE(in.good()) << name;
    nlohmann::json j;
    if (in) in >> j;
    return j;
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

// The delivered soil's reported phi and c against a least-squares line
// computed here through its reported (sigma, tau) peaks.
void expect_envelope_is_the_peaks_fit(const nlohmann::json& d) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t r = 0; r < d["peak_shear_stress_Pa"].size(); ++r)
    for (std::size_t k = 0; k < d["peak_shear_stress_Pa"][r].size(); ++k) {
      const double x = d["normal_stress_at_peak_Pa"][r][k], y = d["peak_shear_stress_Pa"][r][k];
      n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx), c = (sy - slope * sx) / n;
  EXPECT_NEAR(d["cohesion_Pa"].get<double>(), c, 1e-6 * std::abs(c) + 1e-6);
  EXPECT_NEAR(d["friction_angle_deg"].get<double>(), std::atan(slope) * 180 / M_PI, 1e-9);
}

}  // namespace

TEST_F(CalibrationFile, ValidFileIsAccepted) {
  EXPECT_EQ(refusal(tiny_calibration()), "");
  const CalibrationSpec s = read_calibration_file(write(tiny_calibration()));
  EXPECT_EQ(s.micro_friction_deg.size(), 2u);
  EXPECT_DOUBLE_EQ(s.shear_micro_cohesion, 0.0);  // friction calibrated cohesionless by default
  // Specimens are bonded at the largest swept strength.
  EXPECT_DOUBLE_EQ(s.shear_specimen.soil.tensile_strength, 0.8e6);
}

TEST_F(CalibrationFile, EmptyGridIsRefusedNamingTheKey) {
  const std::string m = refusal(
      replace(tiny_calibration(), "micro_cohesion = [0.2e6, 0.8e6]", "micro_cohesion = []"));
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
  const std::string m = refusal(replace(tiny_calibration(), "micro_friction_deg = [1.0, 15.0]",
                                        "micro_friction_deg = [3.0, 3.0]"));
  EXPECT_NE(m.find("micro_friction_deg"), std::string::npos) << m;
}

TEST_F(CalibrationFile, TargetBelowTheSweptFrictionIsRefused) {
  const std::string m = refusal(tiny_calibration("0.5"));
  EXPECT_NE(m.find("friction_angle_deg"), std::string::npos) << m;
  EXPECT_NE(m.find("smallest swept micro-friction"), std::string::npos) << m;
}

TEST_F(CalibrationFile, MissingSoilPropertyIsRefused) {
  // The target's cohesion is what the calibration is for.
  const std::string m = refusal(replace(tiny_calibration(), "cohesion = 15e3\n", ""));
  EXPECT_NE(m.find("cohesion"), std::string::npos) << m;
  EXPECT_NE(m.find("[target]"), std::string::npos) << m;
  // A specimen naming a material that does not exist.
  const std::string m2 = refusal(replace(tiny_calibration(), "[shear_specimen]\nsoil = \"soil\"",
                                         "[shear_specimen]\nsoil = \"clay\""));
  EXPECT_NE(m2.find("no [[materials]] entry"), std::string::npos) << m2;
}

TEST_F(CalibrationFile, PhysicallyInvalidValuesAreRefused) {
  EXPECT_NE(refusal(tiny_calibration("75")).find("0 < phi < 60"), std::string::npos);
  EXPECT_NE(refusal(tiny_calibration("28", "-5")).find("must be >= 0"), std::string::npos);
  EXPECT_NE(refusal(replace(tiny_calibration(), "poisson_ratio = 0.28", "poisson_ratio = 0.6"))
                .find("poisson_ratio"),
            std::string::npos);
  EXPECT_NE(refusal(tiny_calibration() + "mystery_key = 1\n").find("mystery_key"),
            std::string::npos);
  const std::string r = refusal(
      replace(tiny_calibration(), "max_iterations = 3", "max_iterations = 3\nreplicates = 0"));
  EXPECT_NE(r.find("replicates"), std::string::npos) << r;
  EXPECT_NE(r.find("1 to 10"), std::string::npos) << r;
  const std::string cr = refusal(replace(tiny_calibration(), "max_iterations = 3",
                                         "max_iterations = 3\ncompression_replicates = 21"));
  EXPECT_NE(cr.find("compression_replicates"), std::string::npos) << cr;
  EXPECT_NE(cr.find("1 to 20"), std::string::npos) << cr;
  // A sequential run's most below its first batch, by key and the bound.
  const std::string rm = refusal(replace(tiny_calibration(), "max_iterations = 3",
                                         "max_iterations = 3\nreplicates = 3\nreplicates_max = 2"));
  EXPECT_NE(rm.find("replicates_max"), std::string::npos) << rm;
  EXPECT_NE(rm.find("replicates (3) to 60"), std::string::npos) << rm;
  const std::string dm = refusal(
      replace(tiny_calibration(), "max_iterations = 3",
              "max_iterations = 3\ndelivered_replicates = 12\ndelivered_replicates_max = 11"));
  EXPECT_NE(dm.find("delivered_replicates_max"), std::string::npos) << dm;
  EXPECT_NE(dm.find("delivered_replicates (12) to 200"), std::string::npos) << dm;
  // A peak window as long as the shear leaves no window to slide.
  const std::string w = refusal(replace(tiny_calibration(), "shear_distance = 0.002",
                                        "shear_distance = 0.002\npeak_window = 0.002"));
  EXPECT_NE(w.find("peak_window"), std::string::npos) << w;
  EXPECT_NE(w.find("< shear_distance"), std::string::npos) << w;
}

namespace {
// The numbers a calibration.json carries that a comparison reads.
nlohmann::json minimal_calibration(double phi_mu, double c_mu, double phi, double c) {
  return {{"fits",
           {{"friction_line", {{"intercept", 17.0}, {"slope", 1.6}}},
            {"slope_fit", {{"a", 1e-4}, {"b", 0.13}}}}},
          {"inversion",
           {{"cohesion_intercept_mean_Pa", -2e4},
            {"micro_friction_deg", phi_mu},
            {"micro_cohesion_Pa", c_mu}}},
          {"result",
           {{"micro_friction_deg", phi_mu},
            {"micro_cohesion_Pa", c_mu},
            {"friction_angle_deg", phi},
            {"cohesion_Pa", c}}},
          {"settings", {{"shear_velocity_m_s", 0.01}}}};
}
}  // namespace

// The report's comparison with a higher-fidelity run: differences and
// relative differences of each compared number, by hand.
TEST_F(CalibrationFile, ReferenceRunDifferencesAreThisMinusReference) {
  const nlohmann::json mine = minimal_calibration(2.0, 8e5, 22.9, 65e3),
                       ref = minimal_calibration(2.5, 7e5, 22.2, 72.6e3);
  const std::string file = (dir_ / "ref.json").string();
  std::ofstream(file) << ref.dump();
  const nlohmann::json r = compare_calibrations(mine, read_reference_calibration(file), file);
  std::map<std::string, nlohmann::json> rows;
  for (const auto& row : r["rows"]) rows[row["quantity"].get<std::string>()] = row;
  EXPECT_NEAR(rows.at("final phi_mu")["difference"].get<double>(), -0.5, 1e-12);
  EXPECT_NEAR(rows.at("final phi_mu")["relative"].get<double>(), -0.2, 1e-12);
  EXPECT_NEAR(rows.at("inverted c_mu")["difference"].get<double>(), 1e5, 1e-6);
  EXPECT_NEAR(rows.at("achieved c")["relative"].get<double>(), (65e3 - 72.6e3) / 72.6e3, 1e-12);
  EXPECT_NEAR(rows.at("eq. 7 slope")["difference"].get<double>(), 0.0, 1e-15);
  EXPECT_EQ(r["settings"]["shear_velocity_m_s"].get<double>(), 0.01);
  // A quantity of one route (t, on the bond route) is compared where both runs
  // have it and listed where only one does; the tied run has none of it.
  EXPECT_EQ(rows.count("final t"), 0u);
  nlohmann::json bond = mine;
  bond["result"]["tensile_strength_Pa"] = 9e5;
  bond["fits"]["friction_line"] = nullptr;  // the bond route fits no eq. 7
  const nlohmann::json rb = compare_calibrations(bond, read_reference_calibration(file), file);
  std::map<std::string, std::string> only;
  for (const auto& n : rb["not_compared"]) only[n["quantity"]] = n["only_in"];
  EXPECT_EQ(only.at("final t"), "this run");
  EXPECT_EQ(only.at("eq. 7 slope"), "the reference");
  // Not a calibration.json: refused naming the file and the missing number.
  nlohmann::json broken = ref;
  broken["result"].erase("cohesion_Pa");
  std::ofstream(file) << broken.dump();
  try {
    read_reference_calibration(file);
    ADD_FAILURE() << "a reference without result.cohesion_Pa was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("result.cohesion_Pa"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ref.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_reference_calibration((dir_ / "none.json").string()), Error);
}

// The delivered soil is judged on specimens the verification did not use (the
// chosen run is the one closest to the target: its own tests carry that
// selection): its cases are the replicates after the most the verification
// may use, whose specimens calibrate.cpp makes with the seeds after theirs.
TEST_F(CalibrationFile, DeliveredSoilIsShearedOnSpecimensOfItsOwn) {
  CalibrationSpec s = read_calibration_file(write(tiny_calibration()));
  s.verification_replicates = 3;
  VerificationRun chosen;
  chosen.phi_mu = 5.0, chosen.c_mu = 0.4e6, chosen.t = s.tied_tensile(0.4e6),
  chosen.contact_E = 53.9e6;
  const std::vector<LabCase> own = delivered_soil_cases(s, chosen);
  ASSERT_EQ(own.size(), 3 * s.normal_pressures.size());
  for (const LabCase& c : own) {
    EXPECT_EQ(c.kind, LabCase::Kind::shear);
    EXPECT_GE(c.replicate, 3);
    EXPECT_LT(c.replicate, 6);
    EXPECT_DOUBLE_EQ(c.micro_cohesion, 0.4e6);
    EXPECT_DOUBLE_EQ(c.tensile_strength, 0.4e6 * s.tensile_to_cohesion);
  }
  const BondStrength bond{0.4e6, s.tied_tensile(0.4e6)};
  const std::vector<LabCase> verification =
      verification_cases(5.0, bond, bond, s.normal_pressures, 53.9e6, "verification", 3, 0);
  for (const LabCase& c : verification) EXPECT_LT(c.replicate, 3);
  // Every replicate above has its specimen made before the sweep.
  EXPECT_EQ(shear_replicates_made_first(s), (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
  // More specimens for the verdict than for a verification run: replicates 3..10.
  s.verification_delivered_replicates = 8;
  const std::vector<LabCase> more = delivered_soil_cases(s, chosen);
  ASSERT_EQ(more.size(), 8 * s.normal_pressures.size());
  std::set<int> seen;
  for (const LabCase& c : more) seen.insert(c.replicate);
  EXPECT_EQ(seen.size(), 8u);
  EXPECT_EQ(*seen.begin(), 3);
  EXPECT_EQ(*seen.rbegin(), 10);
  EXPECT_EQ(shear_replicates_made_first(s).size(), 11u);
  // Sequential verification runs of up to 5 specimens: the delivered soil's
  // begin after them (replicates 5..12), and replicates 3 and 4 are made only
  // if a run asks for them.
  s.verification_replicates_max_ = 5;
  const std::vector<LabCase> after = delivered_soil_cases(s, chosen);
  std::set<int> beyond;
  for (const LabCase& c : after) beyond.insert(c.replicate);
  EXPECT_EQ(*beyond.begin(), 5);
  EXPECT_EQ(*beyond.rbegin(), 12);
  EXPECT_EQ(shear_replicates_made_first(s),
            (std::vector<std::size_t>{0, 1, 2, 5, 6, 7, 8, 9, 10, 11, 12}));
  // The second batch of the delivered soil's check: replicates 13..20.
  const std::vector<LabCase> second = delivered_soil_cases(s, chosen, 8, 8);
  EXPECT_EQ(second.front().replicate, 13);
  EXPECT_EQ(second.back().replicate, 20);
}

// A stage that asks for more specimens than were made up front (the delivered
// soil's sequential check) gets them made then: the same specimen, bit for
// bit, as one made up front with that seed, and those held before stay put.
TEST_F(CalibrationFile, SpecimensMadeWhenAskedForAreThoseMadeUpFront) {
  CalibrationSpec s = read_calibration_file(write(tiny_calibration()));
  for (SpecimenSpec* p : {&s.shear_specimen, &s.compression_specimen})
    p->diameter = 0.012, p->height = 0.009;
  ReplicateSpecimens grown, upfront;
  LabCaseSetup a, b;
  make_replicate_specimens(s.shear_specimen, s.compression_specimen, 1, 1, "", 1, grown, a);
  const World* first = a.shear_specimens.at(0);
  LabCase c = make_lab_case(LabCase::Kind::shear, 1.0, {0.0, 0.0}, 30e3, 53.9e6, "test");
  c.replicate = 1;
  a.quiet = true;
  provide_specimens_for({c}, a);
  ASSERT_EQ(a.shear_specimens.size(), 2u);
  EXPECT_EQ(a.compression_specimens.size(), 1u);  // none asked for
  EXPECT_EQ(a.shear_specimens[0], first);
  EXPECT_EQ(a.shear_specs.at(1).seed, s.shear_specimen.seed + 1);
  SpecimenSpec second = s.shear_specimen;
  second.seed += 1;
  make_replicate_specimens(second, s.compression_specimen, 1, 1, "", 1, upfront, b);
  EXPECT_EQ(a.shear_specimens[1]->state_hash(), b.shear_specimens[0]->state_hash());
  EXPECT_EQ(specimen_hash(a.shear_specs[1]), specimen_hash(b.shear_specs[0]));
  provide_specimens_for({c}, a);  // held already: nothing made
  EXPECT_EQ(a.shear_specimens.size(), 2u);
  // A setup with no store to grow says so instead of running a case on no specimen.
  LabCaseSetup fixed = a;
  fixed.specimen_store = nullptr;
  c.replicate = 4;
  EXPECT_THROW(provide_specimens_for({c}, fixed), Error);
}

// The sequential rule's two edges, by hand: t_95(10) = 1.812, so value 25 +-
// 1.812 against 22.2 +- 2 straddles the edge (neither), 30 +- 1.812 lies
// wholly outside, 22.5 +- 1.812 wholly within.
TEST(SequentialVerdict, IntervalWithinOutsideOrStraddling) {
  EXPECT_FALSE(interval_within(25.0, 1.0, 10, 22.2, 2.0));
  EXPECT_FALSE(interval_outside(25.0, 1.0, 10, 22.2, 2.0));
  EXPECT_TRUE(interval_outside(30.0, 1.0, 10, 22.2, 2.0));
  EXPECT_TRUE(interval_outside(14.0, 1.0, 10, 22.2, 2.0));  // below as above
  EXPECT_TRUE(interval_within(22.5, 0.1, 10, 22.2, 2.0));
  EXPECT_FALSE(interval_outside(22.5, 0.1, 10, 22.2, 2.0));
  // Either side of the edge: the interval's near end 0.01 deg beyond or inside it.
  EXPECT_TRUE(interval_outside(22.2 + 2.0 + 1.812 + 0.01, 1.0, 10, 22.2, 2.0));
  EXPECT_FALSE(interval_outside(22.2 + 2.0 + 1.812 - 0.01, 1.0, 10, 22.2, 2.0));
  // Undecided after 12 specimens at 25 +- 1.812: 0.8 deg from the edge, so
  // the half width must shrink by 0.8 / 1.812, about 12 (1.812 / 0.8)^2 = 61.6
  // specimens; from 22.7 (1.5 inside the edge) 12 (1.812 / 1.5)^2 = 17.5.
  EXPECT_NEAR(specimens_to_decide({25.0, 1.0, 10, 22.2, 2.0}, 12), 12 * std::pow(1.812 / 0.8, 2),
              1e-9);
  EXPECT_NEAR(specimens_to_decide({22.7, 1.0, 10, 22.2, 2.0}, 12), 12 * std::pow(1.812 / 1.5, 2),
              1e-9);
  EXPECT_TRUE(std::isinf(specimens_to_decide({2.0, 1.0, 10, 0.0, 2.0}, 12)));  // on the edge
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(interval_outside(30.0, nan, 10, 22.2, 2.0));  // two points: undecided
  EXPECT_FALSE(interval_within(22.2, nan, 10, 22.2, 2.0));
}

// The whole method on tiny specimens: sweep, fits, inversion, verification
// within the file's looser tolerance (5 deg, 25 %: ~300-grain boxes), then a resumed run that
// finds every case done and reruns none of them. The verification runs (up to
// 2 specimens) and the delivered soil's check (up to 3) are sequential here,
// one specimen a batch: one specimen's two peaks leave no interval, so each
// must ask for specimens made after the sweep.
TEST_F(CalibrationFile, EndToEndOnTinySpecimensAndResumeRerunsNothing) {
  const std::string file =
      write(replace(tiny_calibration(), "max_iterations = 3",
                    "max_iterations = 3\nreplicates_max = 2\ndelivered_replicates_max = 3"));
  CalibrateOptions o;
  o.run.output_dir = (dir_ / "out" / "tiny").string();
  o.run.quiet = true;
  const int rc = run_calibration_file(file, o);
  std::ifstream in(dir_ / "out" / "tiny" / "calibration.json");
  ASSERT_TRUE(in.good());
  nlohmann::json j;
  in >> j;
  // Monotone relations: macro friction grows with micro-friction, macro
  // cohesion with micro-cohesion at every micro-friction.
  EXPECT_GT(j["fits"]["friction_line"]["slope"].get<double>(), 0.0);
  // One cohesion line per swept micro-friction (else the loop below checks nothing).
  ASSERT_EQ(j["fits"]["cohesion_lines"].size(), 2u);
  for (const auto& l : j["fits"]["cohesion_lines"]) EXPECT_GT(l["slope"].get<double>(), 0.0);
  const auto& v = j["result"];
  const auto& d = j["delivered_soil_check"];
  std::printf(
      "tiny calibration: rc %d, %zu verification runs, phi %.2f c %.0f; delivered soil "
      "phi %.2f c %.0f; %s\n",
      rc, j["verification"].size(), v["friction_angle_deg"].get<double>(),
      v["cohesion_Pa"].get<double>(), d["friction_angle_deg"].get<double>(),
      d["cohesion_Pa"].get<double>(), d["verdict"].get<std::string>().c_str());
  // The tuned tests (cohesionless shear, compression) meet the target.
  EXPECT_TRUE(v["within_tolerance"].get<bool>()) << v.dump();
  EXPECT_NEAR(v["friction_angle_deg"].get<double>(), 34.0, 5.0);
  EXPECT_NEAR(v["cohesion_Pa"].get<double>(), 15e3, 0.25 * 15e3);
  // The delivered soil's envelope, recomputed here by least squares through
  // the reported (sigma, tau) peaks, and the verdict from its parts.
  expect_envelope_is_the_peaks_fit(d);
  const bool verified = d["friction_within_tolerance"].get<bool>() &&
                        d["cohesion_within_tolerance"].get<bool>() &&
                        d["ucs_consistent_with_envelope"].get<bool>();
  EXPECT_EQ(j["status"].get<std::string>(), verified ? "verified" : "not verified");
  for (const auto& run : j["verification"]) {  // undecided on one specimen: a second batch
    EXPECT_EQ(run["replicates"].get<int>(), 2) << run.dump();
    EXPECT_EQ(run["looks"].get<int>(), 2);
  }
  // The sequential check: batches of one, stopped by its rule, recomputed here
  // from the reported intervals against the file's tolerances.
  const std::size_t specimens = d["peak_shear_stress_Pa"].size();
  EXPECT_GE(specimens, 2u);
  EXPECT_LE(specimens, 3u);
  EXPECT_EQ(d["specimens"].get<std::size_t>(), specimens);
  EXPECT_EQ(d["looks"].get<std::size_t>(), specimens);
  auto outside = [](const nlohmann::json& iv, double target, double tol) {
    return iv.is_array() &&
           (iv[1].get<double>() < target - tol || iv[0].get<double>() > target + tol);
  };
  const bool off = outside(d["friction_angle_interval90_deg"], 34.0, 5.0) ||
                   outside(d["cohesion_interval90_Pa"], 15e3, 0.25 * 15e3);
  const bool both =
      d["friction_within_tolerance"].get<bool>() && d["cohesion_within_tolerance"].get<bool>();
  if (specimens < 3u) {
    EXPECT_TRUE(off || both) << "stopped early without a decision";
  }
  if (!off && !both) {
    EXPECT_EQ(specimens, 3u);
  }
  EXPECT_EQ(rc, verified ? 0 : 3);
  // The soil file carries what was measured on the delivered soil, and the target apart.
  EXPECT_EQ(j["soil"]["macro_cohesion_Pa"], d["cohesion_Pa"]);
  EXPECT_EQ(j["soil"]["macro_friction_angle_deg"], d["friction_angle_deg"]);
  EXPECT_EQ(j["soil"]["target"]["cohesion_Pa"].get<double>(), 15e3);
  EXPECT_EQ(j["soil"]["status"], j["status"]);
  EXPECT_GT(j["cases_run"].get<int>(), 8);
  EXPECT_TRUE(fs::exists(dir_ / "out" / "tiny" / "report.md"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "tiny" / "soil.toml"));
  // A stale cache entry (another model version), with a wrong peak in it, is
  // not used: that one case runs again and the result is unchanged.
  fs::path stale;
  for (const auto& e : fs::directory_iterator(dir_ / "out" / "cases")) stale = e.path();
  ASSERT_FALSE(stale.empty());
  nlohmann::json entry;
  std::ifstream(stale) >> entry;
  entry["model_version"] = entry["model_version"].get<int>() - 1;
  entry["peak"] = 1.0;
  std::ofstream(stale) << entry.dump();
  // Resume: the same file again finds every other case under its hash.
  o.run.force = true;
  EXPECT_EQ(run_calibration_file(file, o), rc);
  std::ifstream in2(dir_ / "out" / "tiny" / "calibration.json");
  nlohmann::json j2;
  in2 >> j2;
  EXPECT_EQ(j2["cases_run"].get<int>(), 1);
  EXPECT_EQ(j2["cases_reused"].get<int>() + 1,
            j["cases_run"].get<int>() + j["cases_reused"].get<int>());
  EXPECT_EQ(j2["result"]["cohesion_Pa"], v["cohesion_Pa"]);  // same bits
  EXPECT_EQ(j2["delivered_soil_check"]["cohesion_Pa"], d["cohesion_Pa"]);
}

// The bond route end to end ([sweep] tensile_strength): t swept as an axis of
// its own, phi and c fitted as planes in (c_mu, t), and the runs and the
// delivered soil at the inverted t. The planes are recomputed here from the
// reported envelopes by the closed form of a 2 x 2 factorial design (each
// slope the mean difference between its levels over their spacing).
TEST_F(CalibrationFile, BondRouteSweepsTensileStrengthAndDeliversTheInvertedT) {
  terron::testing::TinyCalibration t;
  t.name = "tiny_bond";
  // phi 34 deg at c 3 kPa lies outside what this grid gives: it grows once towards it.
  t.target = "friction_angle_deg = 34.0\ncohesion = 3e3\nyoungs_modulus = 53.9e6\n";
  t.sweep =
      "micro_friction_deg = [1.0]\nnormal_pressures = [30e3, 90e3]\n"
      "micro_cohesion = [0.2e6, 0.8e6]\n";
  t.sweep_extra =
      "cohesion_from = \"direct_shear\"\ntensile_strength = [0.2e6, 0.8e6]\n"
      "extend_towards_target = 1\n";
  t.verification = "friction_tolerance_deg = 5.0\ncohesion_tolerance = 0.25\nmax_iterations = 2\n";
  int rc = 0;
  nlohmann::json j = run_and_read(write(t.text()), "tiny_bond", rc);
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(rc, j["status"] == "verified" ? 0 : 3);
  // The growth, by the rule recomputed here: each axis whose end the closest
  // point sat on steps one spacing beyond it, a low end to half of it (0.2 - 0.6
  // MPa would be negative).
  const auto& ext = j["sweep"]["extensions"];
  ASSERT_EQ(ext.size(), 1u) << j["sweep"]["extensions"].dump();
  std::set<double> c_values = {0.2e6, 0.8e6}, t_values = {0.2e6, 0.8e6};
  for (const auto& g : ext[0]["steps"]) {
    const double from = g["from"], to = g["to"];
    EXPECT_DOUBLE_EQ(to, from == 0.2e6 ? 0.1e6 : from + 0.6e6) << g.dump();
    if (g["axis"] == "tensile_strength_Pa") t_values.insert(to);
    if (g["axis"] == "micro_cohesion_Pa") c_values.insert(to);
  }
  EXPECT_FALSE(ext[0]["steps"].empty());
  const auto& env = j["fits"]["envelopes"];
  ASSERT_EQ(env.size(), c_values.size() * t_values.size());  // the grown grid, every point run
  EXPECT_EQ(ext[0]["envelopes_added"].get<std::size_t>(), env.size() - 4);
  // On a full grid the centred axes are orthogonal, so each plane slope is
  // the one-axis regression sum (x - mean) y / sum (x - mean)^2 (closed form).
  auto slope = [&](const char* axis, const char* of) {
    double mx = 0;
    for (const auto& e : env) mx += e[axis].get<double>() / double(env.size());
    double sxy = 0, sxx = 0;
    for (const auto& e : env) {
      const double dx = e[axis].get<double>() - mx;
      sxy += dx * e[of].get<double>(), sxx += dx * dx;
    }
    return sxy / sxx;
  };
  const auto& bp = j["fits"]["bond_planes"];
  const double phi_c = slope("micro_cohesion_Pa", "friction_angle_deg");
  const double phi_t = slope("tensile_strength_Pa", "friction_angle_deg");
  const double c_t = slope("tensile_strength_Pa", "cohesion_Pa");
  EXPECT_NEAR(bp["friction"]["per_unit_of"]["micro_cohesion_Pa"].get<double>(), phi_c,
              1e-9 * std::abs(phi_c) + 1e-15);
  EXPECT_NEAR(bp["friction"]["per_unit_of"]["tensile_strength_Pa"].get<double>(), phi_t,
              1e-9 * std::abs(phi_t) + 1e-15);
  EXPECT_NEAR(bp["cohesion"]["per_unit_of"]["tensile_strength_Pa"].get<double>(), c_t,
              1e-9 * std::abs(c_t));
  EXPECT_GT(c_t, 0.0);  // c grows with the bonds' tensile strength
  EXPECT_FALSE(bp["friction"]["per_unit_of"].contains("micro_friction_deg"));  // one phi_mu
  EXPECT_TRUE(j["fits"]["friction_line"].is_null());
  // The first run is at the inversion's (c_mu, t); each run lies in the grown box
  // (no extrapolation allowed), and the delivered soil carries the chosen run's t.
  const auto& inv = j["inversion"];
  const auto& first = j["verification"][0];
  EXPECT_EQ(first["tensile_strength_Pa"], inv["tensile_strength_Pa"]);
  EXPECT_EQ(first["micro_cohesion_Pa"], inv["micro_cohesion_Pa"]);
  for (const auto& r : j["verification"]) {
    EXPECT_GE(r["tensile_strength_Pa"].get<double>(), *t_values.begin() * (1 - 1e-9));
    EXPECT_LE(r["tensile_strength_Pa"].get<double>(), *t_values.rbegin() * (1 + 1e-9));
    EXPECT_GE(r["micro_cohesion_Pa"].get<double>(), *c_values.begin() * (1 - 1e-9));
    EXPECT_LE(r["micro_cohesion_Pa"].get<double>(), *c_values.rbegin() * (1 + 1e-9));
    EXPECT_FALSE(r["extrapolated"].get<bool>());
    EXPECT_EQ(r["shear_tensile_strength_Pa"], r["tensile_strength_Pa"]);
  }
  EXPECT_EQ(j["soil"]["tensile_strength"], j["result"]["tensile_strength_Pa"]);
  EXPECT_EQ(j["soil"]["cohesion"], j["result"]["micro_cohesion_Pa"]);
  EXPECT_TRUE(fs::exists(dir_ / "out" / "tiny_bond" / "report.md"));
}

// Packings tried in turn ([sweep] deposition_friction_deg) end to end: a
// target no packing reaches (phi 55 deg) makes the calibration try both, keep
// the one whose reported closest point misses by the least (recomputed here
// from the reported closest phi and c and the tolerances), run every later
// stage on that packing's specimens and write its deposition friction into the
// soil file. The looser packing (settled at 20 deg) is the more porous one.
TEST_F(CalibrationFile, PackingsAreTriedInTurnAndTheKeptOneIsDelivered) {
  terron::testing::TinyCalibration t;
  t.name = "tiny_packing";
  t.target = "friction_angle_deg = 55.0\ncohesion = 3e3\nyoungs_modulus = 53.9e6\n";
  terron::testing::sweep_two_packings(t);
  t.verification = "friction_tolerance_deg = 5.0\ncohesion_tolerance = 0.25\nmax_iterations = 1\n";
  int rc = 0;
  nlohmann::json j = run_and_read(write(t.text()), "tiny_packing", rc);
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(rc, 3);  // phi 55 deg is beyond these grains: not verified
  const auto& tried = j["packing"]["tried"];
  ASSERT_EQ(tried.size(), 2u) << j["packing"].dump();
  std::size_t least = 0;
  double least_miss = HUGE_VAL;
  for (std::size_t i = 0; i < tried.size(); ++i) {
    EXPECT_FALSE(tried[i]["reachable"].get<bool>());
    const double miss =
        std::max(std::abs(tried[i]["closest_friction_angle_deg"].get<double>() - 55.0) / 5.0,
                 std::abs(tried[i]["closest_cohesion_Pa"].get<double>() - 3e3) / (0.25 * 3e3));
    EXPECT_NEAR(tried[i]["miss_in_tolerances"].get<double>(), miss, 1e-9 * miss);
    if (miss < least_miss) least_miss = miss, least = i;
    EXPECT_GT(tried[i]["cases_run"].get<std::size_t>(), 0u);
    EXPECT_EQ(tried[i]["fits"]["envelopes"].size(), 4u);  // each packing's 2 c_mu x 2 t
  }
  EXPECT_EQ(tried[least]["fits"], j["fits"]);  // the kept one's are the calibration's
  EXPECT_GT(tried[1]["porosity"].get<double>(), tried[0]["porosity"].get<double>());
  const double kept = tried[least]["deposition_friction_deg"];
  EXPECT_EQ(j["packing"]["chosen_deposition_friction_deg"].get<double>(), kept);
  EXPECT_EQ(j["specimens"]["shear"]["deposition_friction_deg"].get<double>(), kept);
  EXPECT_EQ(j["specimens"]["compression"]["deposition_friction_deg"].get<double>(), kept);
  EXPECT_EQ(j["soil"]["deposition_friction_deg"].get<double>(), kept);
  EXPECT_EQ(j["specimens"]["shear"]["porosity"], tried[least]["porosity"]);
  std::ifstream report(dir_ / "out" / "tiny_packing" / "report.md");
  const std::string text((std::istreambuf_iterator<char>(report)), {});
  EXPECT_NE(text.find("## Packing"), std::string::npos);
}

// A cohesionless target (a sand: [target] cohesion = 0) is calibrated without
// bonds and without a compression test, its c judged in Pa.
TEST_F(CalibrationFile, CohesionlessTargetIsReadWithoutBondsOrCompression) {
  const std::string text = terron::testing::tiny_sand_calibration().text();
  ASSERT_EQ(refusal(text), "");
  const CalibrationSpec s = read_calibration_file(write(text));
  EXPECT_TRUE(s.cohesionless());
  EXPECT_TRUE(s.micro_cohesion.empty());
  EXPECT_EQ(s.compression_replicates(), 0);
  EXPECT_EQ(s.cohesion_tolerance_abs(), 10e3);
  EXPECT_EQ(s.shear_specimen.soil.cohesion, 0.0);
  EXPECT_EQ(s.shear_specimen.soil.tensile_strength, 0.0);
  EXPECT_NEAR(s.cohesion_miss(-5e3), -0.5, 1e-15);
  const std::string d = describe_calibration(s);
  EXPECT_NE(d.find("none (a cohesionless target"), std::string::npos) << d;
  EXPECT_NE(d.find("|c| <= 10000 Pa"), std::string::npos) << d;
}

// A cohesionless file without a phi_mu grid gets one from its target: half,
// once and twice (34 - 20.8) / 0.80 = 16.5 deg; a bonded file still must give it.
TEST_F(CalibrationFile, CohesionlessTargetWithoutAGridGetsOneFromTheTarget) {
  terron::testing::TinyCalibration t = terron::testing::tiny_sand_calibration();
  t.sweep = "normal_pressures = [30e3, 90e3]\n";
  const CalibrationSpec s = read_calibration_file(write(t.text()));
  EXPECT_TRUE(s.micro_friction_from_target);
  ASSERT_EQ(s.micro_friction_deg.size(), 3u);
  EXPECT_NEAR(s.micro_friction_deg[0], 8.25, 1e-12);
  EXPECT_NEAR(s.micro_friction_deg[1], 16.5, 1e-12);
  EXPECT_NEAR(s.micro_friction_deg[2], 33.0, 1e-12);
  EXPECT_NE(describe_calibration(s).find("from the target"), std::string::npos);
  EXPECT_NEAR(friction_grid_from_target(22.0)[1], 4.0, 1e-12);  // kept within 4-30 deg
  EXPECT_NEAR(friction_grid_from_target(50.0)[1], 30.0, 1e-12);
  const std::string m =
      refusal(replace(tiny_calibration(), "micro_friction_deg = [1.0, 15.0]\n", ""));
  EXPECT_NE(m.find("micro_friction_deg"), std::string::npos) << m;
}

// What a cohesionless target does not use is refused, naming the key and why.
TEST_F(CalibrationFile, CohesionlessTargetRefusesWhatItDoesNotUse) {
  using terron::testing::TinyCalibration;
  auto refused_for = [&](const TinyCalibration& t, const std::string& key) {
    const std::string m = refusal(t.text());
    EXPECT_NE(m.find(key), std::string::npos) << m;
    EXPECT_NE(m.find("cohesionless"), std::string::npos) << m;
  };
  TinyCalibration t = terron::testing::tiny_sand_calibration();
  t.sweep += "micro_cohesion = [0.2e6, 0.8e6]\n";
  refused_for(t, "micro_cohesion");
  t = terron::testing::tiny_sand_calibration();
  t.contact = "cohesion = \"bond\"\n";
  refused_for(t, "[contact] cohesion must be \"none\"");
  t = terron::testing::tiny_sand_calibration();
  t.with_compression = true;
  refused_for(t, "compression_specimen");
  t = terron::testing::tiny_sand_calibration();
  t.verification += "cohesion_tolerance = 0.1\n";
  refused_for(t, "cohesion_tolerance_pa");
  t = terron::testing::tiny_sand_calibration();
  t.target += "youngs_modulus = 20e6\ncalibrate_youngs_modulus = true\n";
  refused_for(t, "calibrate_youngs_modulus");
  // And the tolerance in Pa is not a cohesive target's.
  TinyCalibration bonded;
  bonded.verification += "cohesion_tolerance_pa = 5e3\n";
  const std::string m = refusal(bonded.text());
  EXPECT_NE(m.find("cohesion_tolerance_pa"), std::string::npos) << m;
}

// The modulus stage end to end ([target] calibrate_youngs_modulus) on the
// bond route: each trial's contacts' E recomputed here from the trials before
// it (macro E taken proportional to E for the first step, a power law through
// the last two after), the stop rule, the kept trial the closest, and every
// case of the sweep and the first verification run at the kept E.
TEST_F(CalibrationFile, ModulusStageSweepsAtTheContactsEItChose) {
  terron::testing::TinyCalibration t;
  t.name = "tiny_modulus";
  t.target =
      "friction_angle_deg = 30.0\ncohesion = 20e3\nyoungs_modulus = 10e6\n"
      "calibrate_youngs_modulus = true\n";
  t.sweep =
      "micro_friction_deg = [1.0]\nnormal_pressures = [30e3, 90e3]\n"
      "micro_cohesion = [0.2e6, 0.8e6]\n";
  t.sweep_extra =
      "cohesion_from = \"direct_shear\"\ntensile_strength = [0.2e6, 0.8e6]\n"
      "extend_towards_target = 0\n";
  t.verification =
      "friction_tolerance_deg = 5.0\ncohesion_tolerance = 0.25\nmax_iterations = 1\n"
      "replicates = 1\ndelivered_replicates = 1\ndelivered_replicates_max = 1\n";
  int rc = 0;
  nlohmann::json j = run_and_read(write(t.text()), "tiny_modulus", rc);
  ASSERT_FALSE(j.is_null());
  const auto& m = j["modulus_stage"];
  ASSERT_TRUE(m["ran"].get<bool>()) << m.dump();
  const auto& trials = m["trials"];
  ASSERT_GE(trials.size(), 1u);
  ASSERT_LE(trials.size(), std::size_t(terron::kModulusTrialsMax));
  const double target = 10e6, tol = 0.10;
  auto E = [&](std::size_t n) { return trials[n]["contact_youngs_modulus_Pa"].get<double>(); };
  auto M = [&](std::size_t n) { return trials[n]["macro_youngs_modulus_Pa"].get<double>(); };
  EXPECT_EQ(E(0), 53.9e6);  // the file's E
  for (std::size_t n = 1; n < trials.size(); ++n) {
    double b = 1.0;
    if (n >= 2)
      b = std::clamp(std::log(M(n - 1) / M(n - 2)) / std::log(E(n - 1) / E(n - 2)), 0.5, 1.5);
    const double factor = std::clamp(std::pow(target / M(n - 1), 1.0 / b), 0.25, 4.0);
    EXPECT_NEAR(E(n), E(n - 1) * factor, 1e-9 * E(n)) << n;
    EXPECT_GT(std::abs(M(n - 1) / target - 1.0), 0.5 * tol) << n;  // it went on only when off
  }
  // ...and stopped only within half the tolerance, at the most trials, or with a reason.
  const std::size_t last = trials.size() - 1;
  EXPECT_TRUE(std::abs(M(last) / target - 1.0) <= 0.5 * tol ||
              trials.size() == std::size_t(terron::kModulusTrialsMax) ||
              !m["note_on_trials"].get<std::string>().empty())
      << m.dump();
  std::size_t best = 0;
  for (std::size_t n = 1; n < trials.size(); ++n)
    if (std::abs(M(n) / target - 1) < std::abs(M(best) / target - 1)) best = n;
  const double kept = m["contact_youngs_modulus_Pa"];
  EXPECT_EQ(kept, E(best));
  EXPECT_EQ(m["within_tolerance"].get<bool>(), std::abs(M(best) / target - 1.0) <= tol);
  std::size_t sweep_cases = 0;
  for (const auto& c : j["curves"])
    if (c["stage"] == "sweep") {
      ++sweep_cases;
      EXPECT_EQ(c["contact_youngs_modulus_Pa"], kept);
    }
  EXPECT_EQ(sweep_cases, 4u * 2u);  // 2 c_mu x 2 t x 2 pressures
  EXPECT_EQ(j["verification"][0]["contact_youngs_modulus_Pa"], kept);
  EXPECT_EQ(j["soil"]["youngs_modulus"], j["result"]["contact_youngs_modulus_Pa"]);
}

// The cohesionless route end to end on tiny specimens: eq. 7 alone, phi_mu
// inverted from it (checked here by hand from the reported line), no bonds and
// no compression anywhere, and the delivered soil's verdict recomputed from its
// reported envelope against |c| <= 10 kPa.
TEST_F(CalibrationFile, CohesionlessRouteEndToEnd) {
  terron::testing::TinyCalibration t = terron::testing::tiny_sand_calibration();
  t.verification += "replicates_max = 2\ndelivered_replicates_max = 3\n";
  int rc = 0;
  nlohmann::json j = run_and_read(write(t.text()), "tiny_sand", rc);
  ASSERT_FALSE(j.is_null());
  EXPECT_TRUE(j["sweep"]["compression"].empty());
  EXPECT_TRUE(j["fits"]["cohesion_lines"].is_null());
  EXPECT_TRUE(j["specimens"]["compression"].is_null());
  const auto& fl = j["fits"]["friction_line"];
  ASSERT_GT(fl["slope"].get<double>(), 0.0);
  const double phi_mu = (34.0 - fl["intercept"].get<double>()) / fl["slope"].get<double>();
  EXPECT_NEAR(j["inversion"]["micro_friction_deg"].get<double>(), phi_mu, 1e-9 * phi_mu);
  EXPECT_EQ(j["inversion"]["micro_cohesion_Pa"].get<double>(), 0.0);
  for (const auto& run : j["verification"]) {
    EXPECT_EQ(run["micro_cohesion_Pa"].get<double>(), 0.0);
    EXPECT_EQ(run["tensile_strength_Pa"].get<double>(), 0.0);
    EXPECT_EQ(run["compression_replicates"].get<int>(), 0);
    EXPECT_TRUE(run["ucs_Pa"].is_null());
    EXPECT_TRUE(run["youngs_modulus_Pa"].is_null());
    EXPECT_TRUE(run["cohesion_error"].is_null());
    // The run's c is its envelope's intercept, in Pa against the tolerance.
    EXPECT_EQ(run["cohesion_Pa"], run["envelope_cohesion_Pa"]);
    const bool within = std::abs(run["friction_angle_deg"].get<double>() - 34.0) <= 5.0 &&
                        std::abs(run["cohesion_Pa"].get<double>()) <= 10e3;
    EXPECT_EQ(run["within_tolerance"].get<bool>(), within) << run.dump();
    // Centred: within, and each estimate within half its tolerance (or within
    // its standard error, or its interval within the whole: not recomputed here).
    const bool half_way = std::abs(run["friction_angle_deg"].get<double>() - 34.0) <= 2.5 &&
                          std::abs(run["cohesion_Pa"].get<double>()) <= 5e3;
    if (half_way && within) {
      EXPECT_TRUE(run["centred"].get<bool>()) << run.dump();
    }
    if (!within) {
      EXPECT_FALSE(run["centred"].get<bool>()) << run.dump();
    }
  }
  // The iterations end at the first centred run, not at the first within tolerance.
  const auto& runs = j["verification"];
  for (std::size_t k = 0; k + 1 < runs.size(); ++k)
    EXPECT_FALSE(runs[k]["centred"].get<bool>()) << runs[k].dump();
  const auto& d = j["delivered_soil_check"];
  expect_envelope_is_the_peaks_fit(d);
  EXPECT_FALSE(d["ucs_consistency_required"].get<bool>());
  EXPECT_TRUE(d["ucs_Pa"].is_null());
  EXPECT_TRUE(d["cohesion_from_ucs_Pa"].is_null());  // no UCS, so no c from one
  EXPECT_FALSE(d["ucs_consistent_with_envelope"].get<bool>());
  EXPECT_NE(d["verdict"].get<std::string>().find("no UCS"), std::string::npos) << d["verdict"];
  EXPECT_EQ(d["cohesion_tolerance_Pa"].get<double>(), 10e3);
  auto within = [](const nlohmann::json& iv, double target, double tol) {
    return iv.is_array() && iv[0].get<double>() >= target - tol &&
           iv[1].get<double>() <= target + tol;
  };
  const bool verified = within(d["friction_angle_interval90_deg"], 34.0, 5.0) &&
                        within(d["cohesion_interval90_Pa"], 0.0, 10e3);
  EXPECT_EQ(j["status"].get<std::string>(), verified ? "verified" : "not verified") << d["verdict"];
  EXPECT_EQ(rc, verified ? 0 : 3);
  EXPECT_EQ(j["soil"]["cohesion"].get<double>(), 0.0);
  EXPECT_EQ(j["soil"]["tensile_strength"].get<double>(), 0.0);
  EXPECT_EQ(j["soil"]["macro_cohesion_Pa"], d["cohesion_Pa"]);
  EXPECT_TRUE(j["soil"]["measured"]["ucs_Pa"].is_null());
  EXPECT_TRUE(j["soil"]["measured"]["cohesion_from_ucs_Pa"].is_null());
  EXPECT_EQ(j["tolerance"]["cohesion_Pa"].get<double>(), 10e3);
  EXPECT_TRUE(fs::exists(dir_ / "out" / "tiny_sand" / "report.md"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "tiny_sand" / "soil.toml"));
}
