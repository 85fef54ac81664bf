// A run killed with SIGKILL and run again gives the same results as one never
// interrupted, for the commands that keep work in a cache beside the results:
// `terron run` of a lab file (the specimen, in <out>/../specimens), of a
// tillage file (the soil bin, in <out>/../beds) and `terron calibrate` (the
// specimens and every finished case, in <out>/../cases).
//
// The invariant: a cache entry is either whole or absent, and a leftover
// OUT.incomplete is replaced. A killed run that left a half-written entry the
// rerun trusted would give other numbers (or fail to load): every number of
// summary.json / calibration.json must match the uninterrupted run's to the
// last bit, timing keys aside, and every curve file byte for byte.
//
// Each command is killed several times in one cache root, each time at a
// later point: after 0.3 s; when that attempt has written its 1st, 2nd and 3rd
// file into the cache (a temporary file, its rename, the next file: a
// half-published entry); or, when it has no more cache files to write, once
// its results sit in OUT.incomplete. Then it is run to the end. (Checked by
// hand: publishing the .json before the .h5 makes the rerun fail on the
// half-written .h5.) Inputs are the smallest the readers accept: the file
// takes about 45 s of CPU (90 s on a busy 2-core machine).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "scenario_text.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kMaterials =
    terron::testing::lab_materials("cohesion = 80e3\ntensile_strength = 80e3\n");

// Settled loosely and quickly: the test is about the cache, not the packing.
std::string specimen_body(double diameter, double height) {
  std::ostringstream d, h;
  d << diameter, h << height;
  return terron::testing::lab_specimen(
      d.str(), h.str(), "radius_min = 1.0e-3\nradius_max = 1.5e-3\n",
      "local_damping = 0.4\nsettle_kinetic_ratio = 1e-2\nsettle_max_time = 0.1\n"
      "safety_factor = 0.5\n");
}
std::string specimen(const char* table, double diameter, double height) {
  return "[" + std::string(table) + "]\n" + specimen_body(diameter, height);
}

const std::string kDirectShear = R"(test = "direct_shear"
name = "shear"
seed = 1
[contact]
cohesion = "bond"
)" + kMaterials + specimen("specimen", 0.012, 0.010) +
                                 R"([direct_shear]
normal_pressures = [30e3]
shear_velocity = 0.02
shear_distance = 0.0005
consolidation_max_time = 0.02
)";

const std::string kCompression = R"(test = "unconfined_compression"
name = "ucs"
seed = 1
[contact]
cohesion = "bond"
)" + kMaterials + specimen("specimen", 0.012, 0.018) +
                                 R"([unconfined_compression]
platen_velocity = 0.05
final_strain = 0.02
)";

std::string tillage() {
  return R"(till = "till"
seed = 3
[soil]
radius_min = 4.0e-3
radius_max = 5.0e-3
bulk_density = 1431.3
macro_friction_angle_deg = 22.2
macro_cohesion = 72.6e3
adhesion = 5.42e3
soil_metal_friction_deg = 15.3
[soil.particles]
name = "soil"
density = 2650.0
youngs_modulus = 53.9e6
poisson_ratio = 0.28
friction_angle_deg = 6.4
cohesion = 40e3
tensile_strength = 40e3
damping_normal = 0.3
damping_tangential = 0.3
[bin]
length = 0.09
width = 0.04
soil_depth = 0.03
sides = "periodic"
settle_kinetic_ratio = 1e-2
safety_factor = 0.5
[tool]
mesh = ")" +
         std::string(TERRON_SOURCE_DIR) +
         R"(/meshes/flat_blade.stl"
scale = 0.001
kind = "blade"
rake_angle_deg = 45
working_depth = 0.015
speed = 1.0
distance = 0.03
start_x = 0.03
[output]
vtk_every = 0
)";
}

// A 2 x 2 x 2 bonded shear sweep (the direct-shear route, as Table 1's file;
// test_calibrate runs the compression route) and one verification round
// (tolerances wide open: only the numbers' reproducibility is tested here).
std::string calibration_text() {
  terron::testing::TinyCalibration t;
  t.name = "cal";
  t.target = "friction_angle_deg = 37.0\ncohesion = 20e3\nyoungs_modulus = 53.9e6\n"
             "allow_extrapolation = true\n";
  t.materials = kMaterials;
  t.sweep_extra = "cohesion_from = \"direct_shear\"\n";
  t.shear_specimen = specimen_body(0.012, 0.010);
  t.compression_specimen = specimen_body(0.016, 0.024);
  t.direct_shear =
      "shear_velocity = 0.02\nshear_distance = 0.0005\nconsolidation_max_time = 0.02\n";
  t.compression = "platen_velocity = 0.05\nfinal_strain = 0.03\n";
  t.verification =
      "friction_tolerance_deg = 60.0\ncohesion_tolerance = 10.0\nmax_iterations = 1\n";
  return t.text();
}
const std::string kCalibration = calibration_text();

using Clock = std::chrono::steady_clock;

// What one start of terron did: killed at its kill point, or ended with rc.
struct Attempt {
  bool killed = false;
  int rc = -1;
  double seconds = 0;
};

// Starts terron with `args` in its own process group (its plotting child dies
// with it), output appended to `log`.
pid_t spawn_terron(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all = {TERRON_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log_path = log.string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2);
    ::setenv("OMP_NUM_THREADS", "1", 1);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  if (pid > 0) ::setpgid(pid, pid);  // also here: a kill must not race the child's own call
  return pid;
}

int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

// Runs terron and kills its group with SIGKILL as soon as
// `kill_now(elapsed seconds)` holds, checked every half millisecond.
Attempt run_terron(const std::vector<std::string>& args, const fs::path& log,
                   const std::function<bool(double)>& kill_now) {
  const auto t0 = Clock::now();
  const pid_t pid = spawn_terron(args, log);
  Attempt a;
  if (pid < 0) return a;
  int status = 0;
  for (;;) {
    const double el = std::chrono::duration<double>(Clock::now() - t0).count();
    if (::waitpid(pid, &status, WNOHANG) == pid) break;
    if (kill_now(el)) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      a.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  a.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  a.rc = exit_code(status);
  return a;
}

using Trigger = std::function<bool(double)>;

// A kill point: its name for the log, and what makes the trigger at the start
// of an attempt (so it can tell what that attempt wrote from what was there).
struct KillPoint {
  std::string name;
  std::function<Trigger()> arm;
};

KillPoint after_seconds(double s) {
  return {"after " + std::to_string(s).substr(0, 3) + " s",
          [s] { return [s](double t) { return t > s; }; }};
}

using Snapshot = std::map<std::string, fs::file_time_type>;

Snapshot snapshot(const fs::path& dir) {
  Snapshot m;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    m[it->path().filename().string()] = fs::last_write_time(it->path(), ec);
  return m;
}

// Kills once this attempt has created or rewritten `n` files in `dir`: with
// n = 1, 2, 3 in turn the kills land at the steps of publishing an entry (its
// temporary file, the rename, the next file).
KillPoint new_files(const fs::path& dir, int n, const std::string& what) {
  return {"at " + what + " file " + std::to_string(n) + " written", [=] {
            const Snapshot before = snapshot(dir);
            return [=](double) {
              int fresh = 0;
              for (const auto& [name, t] : snapshot(dir)) {
                const auto b = before.find(name);
                fresh += b == before.end() || b->second != t;
              }
              return fresh >= n;
            };
          }};
}

// Kills once this attempt has (re)written `file`.
KillPoint written(const fs::path& file, const std::string& what) {
  return {"with " + what, [=] {
            std::error_code ec;
            const auto t0 = fs::last_write_time(file, ec);
            const bool existed = !ec;
            return [=](double) {
              std::error_code e;
              const auto t = fs::last_write_time(file, e);
              return !e && (!existed || t != t0);
            };
          }};
}

// The cache files under a root, for the log.
std::string listing(const fs::path& root) {
  std::string s;
  for (const char* cache : {"specimens", "beds", "cases"}) {
    std::error_code ec;
    for (fs::directory_iterator it(root / cache, ec), end; !ec && it != end; it.increment(ec))
      s += std::string(" ") + cache + "/" + it->path().filename().string();
  }
  return s.empty() ? " (nothing)" : s;
}

// Keys whose values may differ between runs with the same inputs.
bool is_run_dependent(const std::string& key) {
  return key.find("seconds") != std::string::npos || key == "reused" || key == "cases_run" ||
         key == "cases_reused";
}

// Every difference of `b` from `a`, numbers compared bit for bit; paths in
// `b` are read with its root replaced by `a`'s.
void diff_json(const json& a, const json& b, const std::string& at, const std::string& root_a,
               const std::string& root_b, std::vector<std::string>& out) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items())
      if (!is_run_dependent(k)) {
        if (!b.contains(k))
          out.push_back(at + "/" + k + " missing");
        else
          diff_json(v, b.at(k), at + "/" + k, root_a, root_b, out);
      }
    for (const auto& [k, v] : b.items())
      if (!a.contains(k) && !is_run_dependent(k)) out.push_back(at + "/" + k + " added");
  } else if (a.is_array() && b.is_array()) {
    if (a.size() != b.size()) return out.push_back(at + ": array sizes differ");
    for (std::size_t i = 0; i < a.size(); ++i)
      diff_json(a[i], b[i], at + "/" + std::to_string(i), root_a, root_b, out);
  } else if (a.is_number_float() && b.is_number_float()) {
    const double x = a.get<double>(), y = b.get<double>();
    if (std::memcmp(&x, &y, sizeof x) != 0) out.push_back(at + ": " + a.dump() + " vs " + b.dump());
  } else if (a.is_string() && b.is_string()) {
    std::string s = b.get<std::string>();
    for (std::size_t p; (p = s.find(root_b)) != std::string::npos;)
      s.replace(p, root_b.size(), root_a);
    if (s != a.get<std::string>()) out.push_back(at + ": " + a.dump() + " vs " + b.dump());
  } else if (a != b) {
    out.push_back(at + ": " + a.dump() + " vs " + b.dump());
  }
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// The .csv files under `dir`, by path relative to it.
std::vector<std::string> csv_files(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".csv") v.push_back(fs::relative(e.path(), dir).string());
  std::sort(v.begin(), v.end());
  return v;
}

class KillResume : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("terron_kill_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "A");
    fs::create_directories(dir_ / "B");
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);  // kept to look at when the test failed
  }

  // Runs `command input -o ROOT/name` into A uninterrupted, then into B killed
  // at each of `kills` (points in B's cache folder `cache`) and run
  // again to the end; expects `result` (a JSON file in the output) and the
  // curves to be the same.
  void expect_resumed_run_matches(
      const std::string& command, const std::string& input_text, const std::string& name,
      const std::string& cache, const std::string& result,
      const std::function<std::vector<KillPoint>(const fs::path&)>& kills) {
    const fs::path input = dir_ / "input.toml";
    std::ofstream(input) << input_text;
    auto args = [&](const char* root) {
      std::vector<std::string> a = {command, "-q", input.string(), "-o",
                                    (dir_ / root / name).string()};
      if (command == "calibrate") a.insert(a.end(), {"--jobs", "1"});
      return a;
    };
    const auto never = [](double) { return false; };
    const Attempt a = run_terron(args("A"), dir_ / "A.log", never);
    // 0 verified, 3 finished but not verified (a calibration on specimens this
    // small has no degrees of freedom left to verify): both are results.
    ASSERT_TRUE(a.rc == 0 || a.rc == 3) << "rc " << a.rc << ": " << slurp(dir_ / "A.log");
    const fs::path out_b = dir_ / "B" / name, cache_b = dir_ / "B" / cache;
    // Killed at each point in turn, or else once its results sit in
    // OUT.incomplete (an attempt that needs to write no more cache files),
    // so that every attempt leaves a half-done run behind.
    const KillPoint results = written(out_b.string() + ".incomplete/" + result, "");
    for (const KillPoint& k : kills(cache_b)) {
      const Trigger at = k.arm(), at_results = results.arm();
      bool at_point = false;
      const Attempt b = run_terron(args("B"), dir_ / "B.log",
                                   [&](double t) { return (at_point = at(t)) || at_results(t); });
      std::printf("  %s %s: %s after %.2f s; cache:%s\n", name.c_str(), k.name.c_str(),
                  !b.killed  ? "ended"
                  : at_point ? "killed"
                             : "killed at the results instead",
                  b.seconds, listing(dir_ / "B").c_str());
      EXPECT_TRUE(b.killed) << k.name << ": the run ended first, rc " << b.rc;
      EXPECT_FALSE(fs::exists(out_b)) << k.name << ": a killed run published results";
    }
    // The last kill left OUT.incomplete behind: the rerun must replace it.
    EXPECT_TRUE(fs::exists(out_b.string() + ".incomplete"));
    const Attempt b = run_terron(args("B"), dir_ / "B.log", never);
    ASSERT_EQ(b.rc, a.rc) << "the rerun after the kills failed:\n" << slurp(dir_ / "B.log");
    EXPECT_FALSE(fs::exists(out_b.string() + ".incomplete"));
    expect_same_results(dir_ / "A" / name, out_b, result, dir_ / "A", dir_ / "B");
  }

  // `result` (JSON) and the curves in `out_b` are those in `out_a`, paths in
  // `out_b`'s under `root_b` read as under `root_a`.
  void expect_same_results(const fs::path& out_a, const fs::path& out_b, const std::string& result,
                           const fs::path& root_a, const fs::path& root_b) {
    const json ja = json::parse(slurp(out_a / result)), jb = json::parse(slurp(out_b / result));
    std::vector<std::string> diffs;
    diff_json(ja, jb, result, root_a.string(), root_b.string(), diffs);
    std::string all;
    for (std::size_t i = 0; i < diffs.size() && i < 20; ++i) all += "\n  " + diffs[i];
    EXPECT_TRUE(diffs.empty()) << diffs.size() << " differences from " << out_a << ":" << all;
    const std::vector<std::string> curves = csv_files(out_a);
    EXPECT_FALSE(curves.empty());
    EXPECT_EQ(curves, csv_files(out_b));
    for (const std::string& c : curves)
      EXPECT_TRUE(slurp(out_a / c) == slurp(out_b / c)) << c << " differs";
  }

  fs::path dir_;
};

// The kill points of a run whose cache holds one .h5 + .json entry.
// (Each attempt is also killed at its results if it gets there first.)
std::vector<KillPoint> entry_kill_points(const fs::path& cache) {
  return {after_seconds(0.3), new_files(cache, 1, "cache"), new_files(cache, 2, "cache"),
          new_files(cache, 3, "cache")};
}

}  // namespace

TEST_F(KillResume, LabDirectShearSpecimenCache) {
  expect_resumed_run_matches("run", kDirectShear, "shear", "specimens", "summary.json",
                             entry_kill_points);
}

TEST_F(KillResume, LabUnconfinedCompressionSpecimenCache) {
  expect_resumed_run_matches("run", kCompression, "ucs", "specimens", "summary.json",
                             entry_kill_points);
}

TEST_F(KillResume, TillageSoilBinCache) {
  expect_resumed_run_matches("run", tillage(), "till", "beds", "summary.json", entry_kill_points);
}

// Two caches: the specimens, then one file per finished case.
TEST_F(KillResume, CalibrationSpecimenAndCaseCaches) {
  expect_resumed_run_matches(
      "calibrate", kCalibration, "cal", "cases", "calibration.json", [](const fs::path& cases) {
        const fs::path specimens = cases.parent_path() / "specimens";
        return std::vector<KillPoint>{new_files(specimens, 1, "specimen"),
                                      new_files(cases, 1, "case"), new_files(cases, 4, "case")};
      });
}

// Not a kill, but the same invariant: runs that make the same cache entry at
// the same moment (a sweep started twice, ctest -j) must each publish it whole
// and finish, with equal results. (Before the temporary files were named by
// process, one of two such runs failed about one time in three: the HDF5
// temporary was locked by the other.)
TEST_F(KillResume, TwoLabRunsAtOnceShareOneSpecimenCache) {
  const fs::path input = dir_ / "input.toml";
  std::ofstream(input) << kDirectShear;
  const std::vector<std::string> names = {"a", "b"};
  std::vector<pid_t> pids;
  for (const auto& n : names)
    pids.push_back(spawn_terron({"run", "-q", input.string(), "-o", (dir_ / n).string()},
                                dir_ / (n + ".log")));
  for (std::size_t k = 0; k < pids.size(); ++k) {
    int status = 0;
    ASSERT_GT(pids[k], 0);
    ::waitpid(pids[k], &status, 0);
    EXPECT_EQ(exit_code(status), 0) << names[k] << ":\n" << slurp(dir_ / (names[k] + ".log"));
  }
  if (HasFailure()) return;
  expect_same_results(dir_ / "a", dir_ / "b", "summary.json", dir_ / "a", dir_ / "b");
}

// The narrowest kill point, made by hand: killed after making its work folder
// and before marking it as terron's, a run leaves an empty OUT.incomplete. It
// holds nothing, so the rerun must replace it rather than refuse it as a
// folder terron did not make.
TEST_F(KillResume, EmptyWorkFolderLeftByAKillIsReplaced) {
  const fs::path input = dir_ / "s.toml", out = dir_ / "out";
  std::ofstream(input) << terron::testing::small_scenario(300);
  fs::create_directories(out.string() + ".incomplete");
  const Attempt a = run_terron({"run", "-q", input.string(), "-o", out.string()}, dir_ / "run.log",
                               [](double) { return false; });
  EXPECT_EQ(a.rc, 0) << slurp(dir_ / "run.log");
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out.string() + ".incomplete"));
}
