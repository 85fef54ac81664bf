// The terron command end to end: a run writes its results only when it
// finished, never replaces earlier results unasked, and a run interrupted and
// restarted from its checkpoint ends with the same bits as one uninterrupted.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "scenario_text.hpp"

namespace fs = std::filesystem;

static fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("terron_cli_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

static int run_terron(const std::string& args) {
  const std::string cmd = std::string(TERRON_BINARY) + " " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static nlohmann::json summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

TEST(Cli, RunWritesResultsAndRefusesToOverwrite) {
  const fs::path d = temp_dir("run");
  std::ofstream(d / "s.toml") << terron::testing::small_scenario(300);
  const std::string out = (d / "out").string();
  ASSERT_EQ(run_terron("run -q " + (d / "s.toml").string() + " -o " + out), 0);
  for (const char* f : {"summary.json", "history.csv", "final.h5", "vtk/small.pvd"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  EXPECT_FALSE(fs::exists(out + ".incomplete"));
  const auto j = summary(out);
  EXPECT_EQ(j["status"], "finished");
  EXPECT_EQ(j["particles"], 300);
  EXPECT_NEAR(j["time_s"].get<double>(), 0.006, 1e-9 + j["time_step_s"].get<double>());
  // The history has one row per 0.5 ms plus the last.
  std::ifstream h(fs::path(out) / "history.csv");
  int rows = -1;
  for (std::string line; std::getline(h, line);) ++rows;
  EXPECT_NEAR(rows, 13, 1);
  // A second run into the same folder is refused and changes nothing.
  const auto before = fs::last_write_time(fs::path(out) / "summary.json");
  EXPECT_EQ(run_terron("run -q " + (d / "s.toml").string() + " -o " + out), 2);
  EXPECT_EQ(fs::last_write_time(fs::path(out) / "summary.json"), before);
  fs::remove_all(d);
}

TEST(Cli, RestartFromCheckpointReachesTheSameBits) {
  const fs::path d = temp_dir("restart");
  std::ofstream(d / "s.toml") << terron::testing::small_scenario(300);
  const std::string s = (d / "s.toml").string();
  ASSERT_EQ(run_terron("run -q " + s + " -o " + (d / "full").string()), 0);
  // Interrupted inside the first stage; its checkpoint stays in .incomplete.
  ASSERT_EQ(run_terron("run -q " + s + " -o " + (d / "part").string() + " --stop-after 0.003"), 4);
  const fs::path ckpt = d / "part.incomplete" / "checkpoint.h5";
  ASSERT_TRUE(fs::exists(ckpt));
  EXPECT_FALSE(fs::exists(d / "part"));  // an interrupted run never looks finished
  fs::copy_file(ckpt, d / "saved.h5");
  ASSERT_EQ(run_terron("run -q " + s + " -o " + (d / "rest").string() + " --restart " +
                       (d / "saved.h5").string()),
            0);
  EXPECT_EQ(summary(d / "full")["state_hash"], summary(d / "rest")["state_hash"]);
  EXPECT_EQ(summary(d / "full")["steps"], summary(d / "rest")["steps"]);
  // A checkpoint of another scenario is refused.
  std::ofstream(d / "other.toml") << terron::testing::small_scenario(301);
  EXPECT_EQ(run_terron("run -q " + (d / "other.toml").string() + " -o " + (d / "x").string() +
                       " --restart " + (d / "saved.h5").string()),
            2);
  fs::remove_all(d);
}

TEST(Cli, CheckPrintsDerivedQuantitiesAndListModelsNamesUnits) {
  const fs::path d = temp_dir("check");
  std::ofstream(d / "s.toml") << terron::testing::small_scenario(300);
  const std::string cmd = std::string(TERRON_BINARY) + " check " + (d / "s.toml").string() + " > " +
                          (d / "check.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(d / "check.txt");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  for (const char* k : {"k_n (pair)", "critical time step", "time step", "particles", "300",
                        "eta_n", "memory estimate"})
    EXPECT_NE(text.find(k), std::string::npos) << k;
  ASSERT_EQ(
      std::system(
          (std::string(TERRON_BINARY) + " --list-models > " + (d / "m.txt").string()).c_str()),
      0);
  std::ifstream m(d / "m.txt");
  const std::string models((std::istreambuf_iterator<char>(m)), {});
  for (const char* k : {"hentz", "viscous", "history", "bond", "rolling_friction", "[Pa]"})
    EXPECT_NE(models.find(k), std::string::npos) << k;
  fs::remove_all(d);
}

TEST(Cli, LabFilesAreCheckedStrictly) {
  const fs::path d = temp_dir("lab");
  const std::string shipped = std::string(TERRON_SOURCE_DIR) + "/scenarios/direct_shear.toml";
  EXPECT_EQ(run_terron("check " + shipped), 0);
  std::ifstream in(shipped);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto p = text.find("shear_velocity =");
  ASSERT_NE(p, std::string::npos);
  text.replace(p, 14, "shear_velocty");
  std::ofstream(d / "bad.toml") << text;
  const std::string cmd = std::string(TERRON_BINARY) + " check " + (d / "bad.toml").string() +
                          " 2> " + (d / "err.txt").string();
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  std::ifstream e(d / "err.txt");
  const std::string err((std::istreambuf_iterator<char>(e)), {});
  EXPECT_NE(err.find("unknown key 'shear_velocty' in [direct_shear]"), std::string::npos) << err;
  EXPECT_NE(err.find("bad.toml:"), std::string::npos) << err;
  fs::remove_all(d);
}

static std::string read_text(const fs::path& f) {
  std::ifstream in(f);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

TEST(Cli, PressuresRunSideBySideGiveTheBitsOfOneAtATime) {
  // Three pressures on two threads: two run at once and the third follows
  // whichever ends first. Each curve must be the file the one-thread run
  // writes, pressure after pressure, to the byte.
  const fs::path d = temp_dir("side_by_side");
  std::ofstream(d / "shear.toml")
      << "test = \"direct_shear\"\nname = \"side\"\nseed = 1\n[contact]\ncohesion = \"bond\"\n" +
             terron::testing::lab_materials("cohesion = 50e3\ntensile_strength = 50e3\n") +
             "[specimen]\n" + terron::testing::lab_specimen("0.020", "0.014") +
             "[direct_shear]\nnormal_pressures = [30e3, 60e3, 90e3]\nshear_velocity = 0.02\n"
             "shear_distance = 0.0008\n";
  const std::string file = (d / "shear.toml").string();
  ASSERT_EQ(run_terron("run -q " + file + " -o " + (d / "one").string() + " --threads 1"), 0);
  const std::string two = std::string(TERRON_BINARY) + " run " + file + " -o " +
                          (d / "two").string() + " --threads 2 > /dev/null 2> " +
                          (d / "two.err").string();
  ASSERT_EQ(WEXITSTATUS(std::system(two.c_str())), 0);
  EXPECT_NE(read_text(d / "two.err").find("2 pressures at a time, 1 thread each"),
            std::string::npos);
  const auto one_summary = summary(d / "one"), two_summary = summary(d / "two");
  ASSERT_EQ(two_summary["tests"].size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto &a = one_summary["tests"][k], &b = two_summary["tests"][k];
    EXPECT_EQ(b["normal_pressure_Pa"], a["normal_pressure_Pa"]);
    EXPECT_EQ(b["peak_shear_stress_Pa"], a["peak_shear_stress_Pa"]);
    EXPECT_EQ(b["shear_steps"], a["shear_steps"]);
    const std::string curve = b["curve"];
    EXPECT_EQ(curve, a["curve"].get<std::string>());
    EXPECT_EQ(read_text(d / "two" / curve), read_text(d / "one" / curve)) << curve;
  }
  fs::remove_all(d);
}
