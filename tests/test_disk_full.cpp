// A full disk never looks like a finished run. Each command is run as the
// user runs it, in a child limited by RLIMIT_FSIZE (`ulimit -f`, with SIGXFSZ
// ignored so that a write past the limit fails with EFBIG instead of killing
// the process): it must stop with exit 2 and the failed file named, publish
// nothing, and leave an earlier finished result in the same place as it was,
// byte for byte. The limit is half the largest result file of an unlimited
// run of the same command, so some result file always hits it.
//
// Also here: the checked writer itself, and result JSON without silent NaNs.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/checked_file.hpp"
#include "io/result_json.hpp"
#include "scenario_text.hpp"

namespace fs = std::filesystem;
using namespace terron;

namespace {

class DiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("terron_disk_full_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }

  // terron ARGS with at most `limit_kib` KiB per file (0: no limit); stderr is
  // kept in err_. Returns the exit code, or 128 + the signal that killed it.
  int terron(const std::string& args, long limit_kib = 0) {
    const fs::path err = dir_ / "stderr.txt";
    std::string cmd = std::string(TERRON_BINARY) + " " + args;
    if (limit_kib > 0)
      cmd = "bash -c \"trap '' XFSZ; ulimit -f " + std::to_string(limit_kib) + "; exec " + cmd +
            "\"";
    const int rc = std::system((cmd + " > /dev/null 2> " + err.string()).c_str());
    std::ifstream in(err);
    err_.assign(std::istreambuf_iterator<char>(in), {});
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
  }

  // The command into OUT unlimited, then again with --force under the limit:
  // refused, the file named, OUT as it was; then into a fresh folder: nothing
  // published. `command` is e.g. "run -q FILE".
  void check_command(const std::string& command) {
    const fs::path out = dir_ / "out" / "result";
    const int first = terron(command + " -o " + out.string());
    ASSERT_TRUE(first == 0 || first == 3) << first << "\n" << err_;  // 3: calibrated, not verified
    ASSERT_TRUE(fs::is_directory(out));
    const std::map<std::string, std::string> before = files(out);
    const long limit = limit_kib(out);
    const fs::path work = out.string() + ".incomplete";

    EXPECT_EQ(terron(command + " --force -o " + out.string(), limit), 2) << err_;
    EXPECT_NE(err_.find("terron: error: "), std::string::npos) << err_;
    EXPECT_NE(err_.find(work.string() + "/"), std::string::npos) << "names the file: " << err_;
    EXPECT_NE(err_.find("File too large"), std::string::npos) << "says why: " << err_;
    EXPECT_TRUE(files(out) == before) << "the earlier result was changed";

    const fs::path fresh = dir_ / "out" / "fresh";
    EXPECT_EQ(terron(command + " -o " + fresh.string(), limit), 2) << err_;
    EXPECT_FALSE(fs::exists(fresh)) << "a failed run was published";
    std::printf("limit %ld KiB: %s", limit, err_.c_str());
  }

  // Every regular file under d by relative path, with its bytes.
  static std::map<std::string, std::string> files(const fs::path& d) {
    std::map<std::string, std::string> m;
    for (const auto& e : fs::recursive_directory_iterator(d))
      if (e.is_regular_file()) {
        std::ifstream in(e.path(), std::ios::binary);
        m[fs::relative(e.path(), d).string()].assign(std::istreambuf_iterator<char>(in), {});
      }
    return m;
  }

  // Half the largest result file, in KiB. Figures are left out: the plot
  // script runs after every other file is written, and a missing matplotlib
  // leaves none.
  static long limit_kib(const fs::path& d) {
    std::uintmax_t largest = 0;
    for (const auto& e : fs::recursive_directory_iterator(d))
      if (e.is_regular_file() && e.path().extension() != ".png")
        largest = std::max(largest, e.file_size());
    return std::max<long>(1, long(largest / 2 / 1024));
  }

  fs::path dir_;
  std::string err_;
};

// Specimen and box of a few hundred grains, short tests.
std::string lab_text(const std::string& test, const std::string& test_table) {
  return "test = \"" + test + R"("
name = "tiny"
seed = 1
[contact]
cohesion = "bond"
)" + terron::testing::lab_materials("cohesion = 80e3\ntensile_strength = 80e3\n") +
         R"([specimen]
soil = "soil"
wall = "steel"
diameter = 0.016
height = 0.014
radius_min = 1.0e-3
radius_max = 1.5e-3
local_damping = 0.4
settle_kinetic_ratio = 1e-2
settle_max_time = 0.05
)" + test_table;
}

// The tiny tillage pass (scenario_text.hpp) has no VTK frames, so that a
// result file (forces.csv, summary.json) is the largest.
std::string tillage_text() { return terron::testing::tiny_tillage(); }

// test_calibrate.cpp's tiny calibration (2 x 2 shear and 2 x 2 compression
// cases) on still fewer and larger grains, loaded faster, verified once; its
// target may lie off the sweep (allow_extrapolation): the test needs results,
// not a good calibration.
std::string calibration_text() {
  terron::testing::TinyCalibration t;
  t.target = "friction_angle_deg = 37.0\ncohesion = 45e3\nyoungs_modulus = 53.9e6\n"
             "allow_extrapolation = true\n";
  const std::string radii = "radius_min = 1.5e-3\nradius_max = 2.0e-3\n";
  t.shear_specimen = terron::testing::lab_specimen(
      "0.020", "0.014", radii,
      "local_damping = 0.4\nsettle_kinetic_ratio = 1e-2\nsettle_max_time = 0.05\n");
  t.compression_specimen = terron::testing::lab_specimen(
      "0.016", "0.024", radii, "local_damping = 0.4\nsettle_kinetic_ratio = 1e-3\n");
  t.direct_shear =
      "shear_velocity = 0.1\nshear_distance = 0.001\nconsolidation_max_time = 0.005\n";
  t.compression = "platen_velocity = 0.05\nfinal_strain = 0.03\n";
  t.verification = "friction_tolerance_deg = 5.0\ncohesion_tolerance = 0.25\nmax_iterations = 1\n";
  return t.text();
}

}  // namespace

TEST_F(DiskFull, ScenarioRun) {
  check_command("run -q " + write("s.toml", terron::testing::small_scenario(300)).string());
}

// final.h5 is the file that fails (no checkpoints before it): HDF5's close of
// a file it could not write must not crash the program at exit (it did: 139).
TEST_F(DiskFull, ScenarioRunFailingInTheFinalCheckpoint) {
  std::string text = terron::testing::small_scenario(300);
  const std::string from = "checkpoint_interval = 0.002";
  text.replace(text.find(from), from.size(), "checkpoint_interval = 0.0");
  const fs::path s = write("s.toml", text);
  const fs::path out = dir_ / "out";
  ASSERT_EQ(terron("run -q " + s.string() + " -o " + out.string()), 0) << err_;
  // Below final.h5, above everything written before it.
  std::uintmax_t others = 0;
  for (const auto& e : fs::recursive_directory_iterator(out))
    if (e.is_regular_file() && e.path().filename() != "final.h5")
      others = std::max(others, e.file_size());
  const std::uintmax_t h5 = fs::file_size(out / "final.h5");
  ASSERT_GT(h5, others + 2048) << "final.h5 is not the largest file";
  const long limit = long((others + h5) / 2 / 1024);
  EXPECT_EQ(terron("run -q " + s.string() + " -o " + (dir_ / "fresh").string(), limit), 2) << err_;
  EXPECT_NE(err_.find("final.h5"), std::string::npos) << err_;
  EXPECT_NE(err_.find("File too large"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "fresh"));
}

// The history is the largest file (a row every 10 us, 50 grains, no
// checkpoints before final.h5): its rows' writes fail during the run.
TEST_F(DiskFull, ScenarioRunFailingInTheHistory) {
  std::string text = terron::testing::small_scenario(50);
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"history_interval = 0.0005",
                                                                     "history_interval = 0.00001"},
                                 {"checkpoint_interval = 0.002", "checkpoint_interval = 0.0"}})
    text.replace(text.find(from), from.size(), to);
  check_command("run -q " + write("s.toml", text).string());
  EXPECT_NE(err_.find("history.csv: cannot write the history (File too large)"), std::string::npos)
      << err_;
}

TEST_F(DiskFull, DirectShear) {
  check_command("run -q " + write("shear.toml", lab_text("direct_shear", R"([direct_shear]
normal_pressures = [30e3]
consolidation_max_time = 0.005
shear_velocity = 0.1
shear_distance = 0.001
)")).string());
}

TEST_F(DiskFull, UnconfinedCompression) {
  check_command("run -q " +
                write("ucs.toml", lab_text("unconfined_compression", R"([unconfined_compression]
platen_velocity = 0.05
final_strain = 0.03
)")).string());
}

TEST_F(DiskFull, Tillage) { check_command("run -q " + write("till.toml", tillage_text()).string()); }

// The rerun finds every case in the cache beside OUT: only the results are written.
TEST_F(DiskFull, Calibrate) {
  check_command("calibrate -q " + write("cal.toml", calibration_text()).string());
}

// ---------------------------------------------------------------- the writer

// A file beyond the limit: the error names it and says why, what was there
// before stays, and no temporary file is left. In a child: the limit and the
// ignored SIGXFSZ must not reach the other tests.
TEST_F(DiskFull, CheckedWriteOfATooLargeFileThrowsNamingItAndKeepsTheOldFile) {
  const fs::path f = dir_ / "result.csv";
  write_file_atomically(f, "old\n");
  const fs::path msg = dir_ / "message.txt";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    int code = 1;
    try {
      write_file_atomically(f, std::string(10000, 'x'));
    } catch (const Error& e) {
      std::ofstream(msg) << e.what();
      code = 0;
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "no terron::Error was thrown";
  std::ifstream in(msg);
  const std::string m((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(m.find(f.string() + ": cannot write its 10000 bytes"), std::string::npos) << m;
  EXPECT_NE(m.find("File too large"), std::string::npos) << m;
  std::ifstream old(f);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(old)), {}), "old\n");
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(DiskFull, CheckedWriteIntoAMissingFolderThrowsNamingTheFile) {
  const fs::path f = dir_ / "no_such_folder" / "summary.json";
  try {
    write_file_atomically(f, "{}\n");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(f.string()), std::string::npos) << m;
    EXPECT_NE(m.find("No such file or directory"), std::string::npos) << m;
  }
}

// ---------------------------------------------------------------- result JSON

TEST(ResultJson, NonFiniteValueIsAnErrorNamingItsKeyPath) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  nlohmann::json j = {{"tests", {{{"normal_pressure_Pa", 30e3}, {"peak_shear_stress_Pa", nan}}}}};
  try {
    checked_result_json(j, "out/summary.json");
    FAIL() << "a NaN peak was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("out/summary.json: result tests[0].peak_shear_stress_Pa is nan"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("expected a finite number"), std::string::npos) << m;
  }
  nlohmann::json inf = {{"dem", {{"draft_mean_N", std::numeric_limits<double>::infinity()}}}};
  EXPECT_THROW(checked_result_json(inf, "s.json"), Error);
  // Even under a standard error's name, infinity is no "undefined".
  EXPECT_THROW(checked_result_json({{"se_slope", std::numeric_limits<double>::infinity()}}, "s"),
               Error);
}

TEST(ResultJson, UndefinedStandardErrorIsNullWithTheReasonBesideIt) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const nlohmann::json j = checked_result_json(
      {{"fits", {{"friction_line", {{"slope", 0.8}, {"se_slope", nan}}}}},
       {"inversion", {{"friction_line_se_at_inversion_deg", nan}}},
       {"verification", {{{"se_ucs_Pa", nan}, {"ucs_Pa", 1e5}}}}},
      "calibration.json");
  const auto& line = j["fits"]["friction_line"];
  EXPECT_TRUE(line["se_slope"].is_null());
  ASSERT_TRUE(line["se_slope_undefined"].is_string());
  EXPECT_NE(line["se_slope_undefined"].get<std::string>().find("degrees of freedom"),
            std::string::npos);
  EXPECT_EQ(line["slope"], 0.8);
  EXPECT_TRUE(j["inversion"]["friction_line_se_at_inversion_deg"].is_null());
  EXPECT_TRUE(j["inversion"].contains("friction_line_se_at_inversion_deg_undefined"));
  EXPECT_TRUE(j["verification"][0]["se_ucs_Pa"].is_null());
  EXPECT_TRUE(j["verification"][0].contains("se_ucs_Pa_undefined"));
  // A checked result checks again unchanged (it is checked before and while written).
  EXPECT_EQ(checked_result_json(j, "calibration.json"), j);
  EXPECT_TRUE(is_standard_error_key("se_cohesion_Pa"));
  EXPECT_FALSE(is_standard_error_key("residual_shear_stress_Pa"));
}
