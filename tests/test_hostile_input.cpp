// Hostile input, file kind by file kind: every case runs the terron binary on
// a broken input and expects a refusal (exit code 1-123, not a signal, not a
// timeout) within seconds, with a message on stderr that names the problem
// (the key, file or value). One row per case; the base files of each kind are
// checked valid first, so that each row breaks exactly one thing.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "scenario_text.hpp"

namespace fs = std::filesystem;

namespace {

using Files = std::map<std::string, std::string>;  // file name in the case folder -> bytes

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const fs::path kSource = TERRON_SOURCE_DIR;

// `text` with `from` replaced by `to`; a base file without `from` is a broken test.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "the base file has no '" << from << "'";
    return text;
  }
  return text.replace(at, from.size(), to);
}

// ---- base files of each kind -------------------------------------------------------------

std::string scenario() { return terron::testing::small_scenario(300); }

// A scenario with a tool mesh (tool.stl beside it).
std::string tool_scenario() {
  return replaced(scenario(), "[[stages]]\nname = \"fall\"", R"([[tools]]
name = "blade"
mesh = "tool.stl"
scale = 0.0002
position = [0.0, 0.0, 0.3]
material = "soil"

[[stages]]
name = "fall")");
}

std::string good_mesh() { return read_text(kSource / "meshes" / "blade_45.stl"); }
std::string good_soil() {
  return read_text(kSource / "scenarios" / "table1_soil_calibration.json");
}

std::string lab() { return read_text(kSource / "scenarios" / "direct_shear.toml"); }

std::string tillage() {
  std::string t = read_text(kSource / "scenarios" / "tillage_blade45.toml");
  t = replaced(t, "\"table1_soil_calibration.json\"", "\"soil.json\"");
  return replaced(t, "\"../meshes/flat_blade.stl\"", "\"blade.stl\"");
}
Files tillage_files() {
  return {{"t.toml", tillage()},
          {"soil.json", good_soil()},
          {"blade.stl", read_text(kSource / "meshes" / "flat_blade.stl")}};
}

std::string calibration() { return read_text(kSource / "scenarios" / "calibration_table1.toml"); }

// ---- broken meshes and soils -------------------------------------------------------------

const std::string kGarbage = "\x7f\x01 this is not a mesh \xff\xfe\n%%%%\n";
// One triangle with its three corners on a line: nothing is left after repairs.
const std::string kDegenerateStl =
    "solid d\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\n"
    "endloop\nendfacet\nendsolid d\n";

std::string soil_with(const std::string& key, const std::string& value) {
  std::string s = good_soil();
  const std::string k = "\"" + key + "\":";
  auto at = s.find(k, s.find("\"soil\""));
  if (at == std::string::npos) {
    ADD_FAILURE() << "no " << key << " in the soil file";
    return s;
  }
  at += k.size();
  const auto end = s.find_first_of(",\n}", at);
  return s.replace(at, end - at, " " + value);
}

// ---- running terron ----------------------------------------------------------------------

struct Outcome {
  int code = -1;           // exit code of terron
  bool exited = false;     // false: killed by a signal
  bool timed_out = false;  // timeout's 124
  double seconds = 0;
  std::string err;
};

Outcome run_terron(const fs::path& dir, const std::string& args, int limit_s = 20) {
  const std::string cmd = "cd '" + dir.string() + "' && timeout " + std::to_string(limit_s) + " '" +
                          std::string(TERRON_BINARY) + "' " + args + " > stdout.txt 2> stderr.txt";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  Outcome o;
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.exited = WIFEXITED(rc);
  o.code = o.exited ? WEXITSTATUS(rc) : -1;
  o.timed_out = o.code == 124;
  o.err = read_text(dir / "stderr.txt");
  return o;
}

fs::path process_dir() {
  return fs::temp_directory_path() / ("terron_hostile_" + std::to_string(::getpid()));
}

// The process's folder goes when its tests end, unless one failed (then it
// is kept to look at).
class RemoveProcessFolder : public ::testing::Environment {
 public:
  void TearDown() override {
    if (!::testing::UnitTest::GetInstance()->Failed()) fs::remove_all(process_dir());
  }
};
[[maybe_unused]] const ::testing::Environment* const kRemoveProcessFolder =
    ::testing::AddGlobalTestEnvironment(new RemoveProcessFolder);

fs::path fresh_dir(const std::string& name) {
  // One folder per process: ctest -j runs the cases side by side, and two of
  // them making the shared checkpoint in one folder removed each other's.
  const fs::path d = process_dir() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_files(const fs::path& dir, const Files& files) {
  for (const auto& [name, bytes] : files) {
    fs::create_directories((dir / name).parent_path());
    std::ofstream(dir / name, std::ios::binary) << bytes;
  }
}

// A real checkpoint of scenario() (made once, by an interrupted run).
const std::string& good_checkpoint() {
  static const std::string bytes = [] {
    const fs::path d = fresh_dir("_checkpoint");
    write_files(d, {{"s.toml", scenario()}});
    const Outcome o = run_terron(d, "run -q s.toml -o out --stop-after 0.0005 --threads 1", 60);
    EXPECT_EQ(o.code, 4) << o.err;
    return read_text(d / "out.incomplete" / "checkpoint.h5");
  }();
  return bytes;
}

// good_checkpoint() with a NaN written into the first particle's x.
std::string nan_checkpoint() {
  const fs::path d = fresh_dir("_nan_checkpoint");
  write_files(d, {{"ck.h5", good_checkpoint()}});
  const std::string path = (d / "ck.h5").string();
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t ds = H5Dopen2(f, "/particles/x", H5P_DEFAULT);
  const hid_t space = H5Dget_space(ds);
  std::vector<double> x(std::size_t(H5Sget_simple_extent_npoints(space)));
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data());
  x[0] = std::nan("");
  H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data());
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(f);
  return read_text(d / "ck.h5");
}

// An HDF5 file that terron did not write.
std::string foreign_hdf5() {
  const fs::path d = fresh_dir("_foreign_hdf5");
  const std::string path = (d / "f.h5").string();
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Gclose(H5Gcreate2(f, "/data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Fclose(f);
  return read_text(path);
}

std::string big_array(std::size_t n) {
  std::string a = "[";
  a.reserve(n * 5);
  for (std::size_t k = 0; k < n; ++k) a += k ? ", 1.5" : "1.5";
  return a + "]";
}

// ---- the battery -------------------------------------------------------------------------

struct Case {
  std::string name;
  std::function<Files()> files;
  std::string args;                // run in the case's folder
  std::vector<std::string> words;  // each must be on stderr
};

Files S(const std::string& text) { return {{"s.toml", text}}; }
Files L(const std::string& text) { return {{"l.toml", text}}; }
Files C(const std::string& text) { return {{"c.toml", text}}; }
Files T(const std::string& text) {
  Files f = tillage_files();
  f["t.toml"] = text;
  return f;
}
Files T_with(const std::string& name, const std::string& bytes) {
  Files f = tillage_files();
  f[name] = bytes;
  return f;
}
Files tools_with(const std::string& mesh) {
  return {{"s.toml", tool_scenario()}, {"tool.stl", mesh}};
}
Files with_checkpoint(const std::string& scenario_text, const std::string& bytes) {
  return {{"s.toml", scenario_text}, {"ck.h5", bytes}};
}

std::string bad_tool_scenario() {
  return replaced(tool_scenario(), "scale = 0.0002", "scale = 0.0002\nsearch = \"bvh\"");
}

int line_of(const std::string& text, const std::string& key) {
  const auto at = text.find("\n" + key);
  return int(std::count(text.begin(), text.begin() + long(at) + 1, '\n')) + 1;
}

std::string mat(const std::string& from, const std::string& to) {
  return replaced(scenario(), from, to);
}

std::vector<Case> cases() {
  const std::string chk_s = "check s.toml", run_s = "run -q s.toml -o out";
  const std::string chk_l = "check l.toml", chk_t = "check t.toml", chk_c = "check c.toml";
  return {
      // Scenario files: syntax, types, keys.
      {"ScenarioSyntaxError",
       [] { return S(mat("seed = 7", "seed = = 7")); },
       chk_s,
       {"s.toml:2", "not valid TOML"}},
      {"ScenarioWrongType",
       [] { return S(mat("count = 300", "count = \"many\"")); },
       chk_s,
       {"count", "\"many\"", "integer"}},
      {"ScenarioUnknownKey",
       [] { return S(mat("density = 2650.0", "densty = 2650.0")); },
       chk_s,
       {"densty", "did you mean 'density'"}},
      {"ScenarioUnknownSection",
       [] { return S(mat("[simulation]", "[simulaton]")); },
       chk_s,
       {"unknown section 'simulaton'", "did you mean 'simulation'"}},
      {"ScenarioMissingName",
       [] { return S(mat("name = \"small\"\n", "")); },
       chk_s,
       {"missing the required key 'name'"}},
      {"ScenarioNoGenerator",
       [] {
         std::string s = scenario();
         const auto a = s.find("[[generate]]"), b = s.find("[[walls]]");
         return S(s.erase(a, b - a));
       },
       run_s,
       {"[[generate]]", "at least one"}},
      {"ScenarioDuplicateStage",
       [] { return S(mat("name = \"bond\"", "name = \"fall\"")); },
       chk_s,
       {"name = \"fall\"", "another stage"}},
      // Non-finite numbers.
      {"ScenarioDurationInf",
       [] { return S(mat("duration = 0.004", "duration = inf")); },
       run_s,
       {"duration = inf", "finite"}},
      {"ScenarioDurationEndless",
       [] { return S(mat("duration = 0.004", "duration = 1e300")); },
       run_s,
       {"[[stages]] durations", "1e+300 s", "at most"}},
      {"ScenarioYoungsModulusInf",
       [] { return S(mat("youngs_modulus = 53.9e6", "youngs_modulus = inf")); },
       chk_s,
       {"youngs_modulus = inf", "finite"}},
      {"ScenarioDensityInf",
       [] { return S(mat("density = 2650.0", "density = +inf")); },
       chk_s,
       {"density = inf", "finite"}},
      {"ScenarioDensityNan",
       [] { return S(mat("density = 2650.0", "density = nan")); },
       chk_s,
       {"density = nan"}},
      {"ScenarioTensileInf",
       [] { return S(mat("tensile_strength = 50e3", "tensile_strength = inf")); },
       chk_s,
       {"tensile_strength = inf"}},
      {"ScenarioTrimAboveNan",
       [] { return S(mat("form_bonds = true", "form_bonds = true\ntrim_above = nan")); },
       chk_s,
       {"trim_above = nan"}},
      {"ScenarioGravityNan",
       [] { return S(mat("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, nan, -9.81]")); },
       chk_s,
       {"gravity", "finite"}},
      // Absurd sizes and counts.
      {"ScenarioCountBillion",
       [] { return S(mat("count = 300", "count = 1000000000")); },
       chk_s,
       {"count = 1000000000", "memory", "GB"}},
      {"ScenarioCount1e18",
       [] { return S(mat("count = 300", "count = 1000000000000000000")); },
       run_s,
       {"count", "memory"}},
      {"ScenarioCountFloat",
       [] { return S(mat("count = 300", "count = 1e18")); },
       chk_s,
       {"count = 1e+18", "integer"}},
      {"ScenarioVtkEveryStep",
       [] { return S(mat("vtk_interval = 0.002", "vtk_interval = 1e-12")); },
       chk_s,
       {"vtk_interval = 1e-12"}},
      {"ScenarioHistoryBelowTimeStep",
       [] { return S(mat("history_interval = 0.0005", "history_interval = 2e-9")); },
       run_s,
       {"history_interval", "time step"}},
      {"ScenarioOverlappingGenerators",
       [] {
         std::string s = scenario();
         const auto a = s.find("[[generate]]"), b = s.find("[[walls]]");
         return S(s.insert(b, s.substr(a, b - a)));
       },
       chk_s,
       {"region", "overlaps"}},
      {"ScenarioHugeArrayNotEchoed",
       [] { return S(mat("density = 2650.0", "density = " + big_array(1000000))); },
       chk_s,
       {"density = [ 1.5, 1.5", "1000000 entries", "expected a number"}},
      {"ScenarioToolErrorHasLine",
       [] {
         return Files{{"s.toml", bad_tool_scenario()}, {"tool.stl", good_mesh()}};
       },
       chk_s,
       {"s.toml:" + std::to_string(line_of(bad_tool_scenario(), "search")) + ":",
        "search = \"bvh\""}},
      // Broken meshes in a scenario.
      {"ScenarioMeshEmpty", [] { return tools_with(""); }, chk_s, {"tool.stl", "empty"}},
      {"ScenarioMeshGarbage", [] { return tools_with(kGarbage); }, chk_s, {"tool.stl"}},
      {"ScenarioMeshDegenerate",
       [] { return tools_with(kDegenerateStl); },
       chk_s,
       {"tool.stl", "triangle"}},
      {"ScenarioMeshMissing", [] { return S(tool_scenario()); }, chk_s, {"tool.stl"}},
      // Checkpoints given by --restart.
      {"RestartTruncatedCheckpoint",
       [] { return with_checkpoint(scenario(), good_checkpoint().substr(0, 3000)); },
       run_s + " --restart ck.h5",
       {"ck.h5"}},
      {"RestartTextFileAsCheckpoint",
       [] { return with_checkpoint(scenario(), "not a checkpoint\n"); },
       run_s + " --restart ck.h5",
       {"ck.h5", "not an HDF5 file"}},
      {"RestartForeignHdf5",
       [] { return with_checkpoint(scenario(), foreign_hdf5()); },
       run_s + " --restart ck.h5",
       {"ck.h5", "not a terron checkpoint"}},
      {"RestartOtherScenario",
       [] { return with_checkpoint(terron::testing::small_scenario(301), good_checkpoint()); },
       run_s + " --restart ck.h5",
       {"ck.h5", "different scenario"}},
      {"RestartNanInCheckpoint",
       [] { return with_checkpoint(scenario(), nan_checkpoint()); },
       run_s + " --restart ck.h5",
       {"ck.h5", "/particles/x", "not a finite number"}},
      {"CheckRestartNanInCheckpoint",
       [] { return with_checkpoint(scenario(), nan_checkpoint()); },
       chk_s + " --restart ck.h5",
       {"ck.h5", "/particles/x", "not a finite number"}},
      {"CheckRestartOnTillageFile",
       [] { return tillage_files(); },
       chk_t + " --restart x.h5",
       {"--restart", "tillage file"}},
      {"RestartMissingCheckpoint",
       [] { return S(scenario()); },
       run_s + " --restart nothere.h5",
       {"nothere.h5", "does not exist"}},
      // Output paths and command lines.
      {"OutputPathIsAFile",
       [] {
         Files f = S(scenario());
         f["taken"] = "a file\n";
         return f;
       },
       "run -q s.toml -o taken",
       {"taken", "not a folder"}},
      {"OutputParentIsAFile",
       [] {
         Files f = S(scenario());
         f["taken"] = "a file\n";
         return f;
       },
       "run -q s.toml -o taken/out",
       {"taken", "not a folder"}},
      {"ThreadsZero", [] { return S(scenario()); }, run_s + " --threads 0", {"--threads"}},
      {"ThreadsNegative", [] { return S(scenario()); }, run_s + " --threads -1", {"--threads"}},
      {"StopAfterNan",
       [] { return S(scenario()); },
       run_s + " --stop-after nan",
       {"--stop-after", "nan"}},
      {"JobsZero", [] { return C(calibration()); }, "calibrate c.toml -o out --jobs 0", {"--jobs"}},
      {"JobsNegative",
       [] { return C(calibration()); },
       "calibrate c.toml -o out --jobs -3",
       {"--jobs"}},
      {"CheckOnAFolder",
       [] {
         return Files{{"adir/keep", ""}};
       },
       "check adir",
       {"adir", "is a folder"}},
      {"ScenarioBinaryGarbage", [] { return S(kGarbage); }, chk_s, {"s.toml:1", "not valid TOML"}},
      {"ScenarioDeepNesting",
       [] {
         return S(mat("seed = 7", "seed = " + std::string(5000, '[') + std::string(5000, ']')));
       },
       chk_s,
       {"s.toml:2", "nested"}},
      {"ScenarioHugeKeyNotEchoed",
       [] { return S(mat("seed = 7", std::string(100000, 'k') + " = 7")); },
       chk_s,
       {"unknown key 'kkkk", "(100000 characters)"}},
      {"ScenarioRegionTooManyGrainsAcross",
       [] { return S(mat("radius = 0.02, height = 0.6", "radius = 1e9, height = 0.6")); },
       chk_s,
       {"region", "grains (2 radius_max) across"}},
      {"ThreadsAbsurd",
       [] { return S(scenario()); },
       run_s + " --threads 100000",
       {"--threads", "1 to 1024"}},
      {"MissingFile",
       [] { return Files{}; },
       "check nothere.toml",
       {"nothere.toml", "cannot open"}},
      {"RunOnCalibrationFile",
       [] { return C(calibration()); },
       "run -q c.toml -o out",
       {"calibration file", "terron calibrate c.toml"}},
      {"CalibrateOnScenarioFile",
       [] { return S(scenario()); },
       "calibrate s.toml -o out",
       {"s.toml", "not a calibration file"}},
      {"RestartOnLabFile",
       [] {
         Files f = L(lab());
         f["ck.h5"] = "x";
         return f;
       },
       "run -q l.toml -o out --restart ck.h5",
       {"--restart", "lab file"}},
      {"StopAfterOnLabFile",
       [] { return L(lab()); },
       "run -q l.toml -o out --stop-after 0.1",
       {"--stop-after", "lab file"}},
      {"RestartOnTillageFile",
       [] { return tillage_files(); },
       "run -q t.toml -o out --restart x.h5",
       {"--restart", "tillage file"}},
      {"StopAfterOnTillageFile",
       [] { return tillage_files(); },
       "run -q t.toml -o out --stop-after 0.1",
       {"--stop-after", "tillage file"}},
      // Lab files.
      {"LabMisspeltSection",
       [] { return L(replaced(lab(), "[direct_shear]", "[direct_sheer]")); },
       chk_l,
       {"unknown section 'direct_sheer'", "did you mean 'direct_shear'"}},
      {"LabUnknownTest",
       [] { return L(replaced(lab(), "test = \"direct_shear\"", "test = \"triaxial\"")); },
       chk_l,
       {"test = \"triaxial\""}},
      {"LabPressureInf",
       [] { return L(replaced(lab(), "[30e3, 50e3, 70e3, 90e3]", "[30e3, inf]")); },
       chk_l,
       {"normal_pressures", "finite"}},
      {"LabPressureTwice",
       [] { return L(replaced(lab(), "[30e3, 50e3, 70e3, 90e3]", "[30e3, 50e3, 30000.2]")); },
       chk_l,
       {"normal_pressures", "30000.2", "shear_30000Pa.csv", "once"}},
      {"LabPoissonRatio",
       [] { return L(replaced(lab(), "poisson_ratio = 0.28", "poisson_ratio = 0.45")); },
       chk_l,
       {"poisson_ratio = 0.45"}},
      {"LabTinyGrains",
       [] {
         std::string l = replaced(lab(), "radius_min = 1.0e-3", "radius_min = 1.0e-6");
         return L(replaced(l, "radius_max = 1.5e-3", "radius_max = 1.0e-6"));
       },
       chk_l,
       {"radius_min", "memory"}},
      {"LabSeedsHuge",
       [] { return L(replaced(lab(), "seeds = 0", "seeds = 100000000000")); },
       chk_l,
       {"seeds", "memory"}},
      {"LabShearEndless",
       [] { return L(replaced(lab(), "shear_velocity = 0.02", "shear_velocity = 1e-300")); },
       chk_l,
       {"shear_velocity = 1e-300", "at most 1000 s"}},
      {"LabFailureBondsOutOfRange",
       [] {
         const std::string u = read_text(kSource / "scenarios" / "unconfined_compression.toml");
         return L(
             replaced(u, "final_strain = 0.20", "final_strain = 0.20\nfailure_broken_bonds = 0.7"));
       },
       chk_l,
       {"failure_broken_bonds", "0.7", "0 <= fraction < 0.5"}},
      {"LabWrongType",
       [] { return L(replaced(lab(), "shear_velocity = 0.02", "shear_velocity = \"fast\"")); },
       chk_l,
       {"shear_velocity", "expected a number"}},
      // Tillage files.
      {"TillageMeshEmpty", [] { return T_with("blade.stl", ""); }, chk_t, {"blade.stl", "empty"}},
      {"TillageMeshGarbage",
       [] { return T_with("blade.stl", kGarbage); },
       chk_t,
       {"[tool] mesh", "blade.stl"}},
      {"TillageMeshDegenerate",
       [] { return T_with("blade.stl", kDegenerateStl); },
       chk_t,
       {"blade.stl", "triangle"}},
      {"TillageMeshMissing",
       [] {
         Files f = tillage_files();
         f.erase("blade.stl");
         return f;
       },
       chk_t,
       {"blade.stl", "no such file"}},
      {"TillageSoilGarbage",
       [] { return T_with("soil.json", "{ not json"); },
       chk_t,
       {"soil.json", "not a calibration.json"}},
      {"TillageSoilPoissonRatio",
       [] { return T_with("soil.json", soil_with("poisson_ratio", "0.45")); },
       chk_t,
       {"soil.json", "poisson_ratio"}},
      {"TillageSoilMissingKey",
       [] {
         std::string s = good_soil();
         return T_with("soil.json", replaced(s, "\"youngs_modulus\"", "\"youngs_modulos\""));
       },
       chk_t,
       {"soil.json", "youngs_modulus"}},
      {"TillageTinyGrains",
       [] {
         std::string t = replaced(tillage(), "radius_min = 4.0e-3", "radius_min = 1.0e-5");
         return T(replaced(t, "radius_max = 5.0e-3", "radius_max = 1.0e-5"));
       },
       chk_t,
       {"radius_min", "memory"}},
      {"TillageMisspeltSection",
       [] { return T(replaced(tillage(), "[tool]", "[tooll]")); },
       chk_t,
       {"unknown section 'tooll'", "did you mean 'tool'"}},
      {"TillageSpeedNan",
       [] { return T(replaced(tillage(), "speed = 1.0", "speed = nan")); },
       chk_t,
       {"speed = nan"}},
      {"TillageSpeedTiny",
       [] { return T(replaced(tillage(), "speed = 1.0", "speed = 1e-300")); },
       chk_t,
       {"speed = 1e-300", "0.01 to 10 m/s"}},
      {"TillageSyntaxError",
       [] { return T(replaced(tillage(), "seed = 1", "seed = [1")); },
       chk_t,
       {"t.toml", "not valid TOML"}},
      // Calibration files.
      {"CalibrateGarbageReference",
       [] {
         Files f = C(calibration());
         f["ref.json"] = "{ \"calibration\": ";
         return f;
       },
       "calibrate c.toml -o out --reference ref.json",
       {"ref.json", "not JSON"}},
      {"CheckReferenceWithoutKeys",
       [] {
         Files f = C(calibration());
         f["ref.json"] = "{ \"calibration\": \"x\" }";
         return f;
       },
       chk_c + " --reference ref.json",
       {"ref.json"}},
      {"CalibrationSyntaxError",
       [] { return C(replaced(calibration(), "seed = 1", "seed = 1 1")); },
       chk_c,
       {"c.toml", "not valid TOML"}},
      {"CalibrationMissingSweep",
       [] { return C(replaced(calibration(), "[sweep]", "[swept]")); },
       chk_c,
       {"unknown section 'swept'", "did you mean 'sweep'"}},
      {"CalibrationCohesionInf",
       [] { return C(replaced(calibration(), "[0.28e6, 0.34e6, 0.40e6]", "[0.28e6, inf]")); },
       chk_c,
       {"micro_cohesion", "finite"}},
      {"CalibrationUnknownTargetKey",
       [] { return C(replaced(calibration(), "adhesion = 5.42e3", "adhesoin = 5.42e3")); },
       chk_c,
       {"adhesoin", "did you mean 'adhesion'"}},
      {"CalibrationTinyGrains",
       [] {
         std::string c = replaced(calibration(), "radius_min = 1.0e-3", "radius_min = 1.0e-6");
         return C(replaced(c, "radius_max = 1.5e-3", "radius_max = 1.0e-6"));
       },
       chk_c,
       {"radius_min", "memory"}},
  };
}

// gtest names a failing row by this, not by its bytes.
[[maybe_unused]] void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class Hostile : public ::testing::TestWithParam<Case> {};

TEST_P(Hostile, IsRefusedNamingTheProblem) {
  const Case& c = GetParam();
  const fs::path d = fresh_dir(c.name);
  write_files(d, c.files());
  const Outcome o = run_terron(d, c.args);
  EXPECT_FALSE(o.timed_out) << c.args << ": still running after 20 s";
  ASSERT_TRUE(o.exited) << c.args << ": killed by a signal\n" << o.err;
  EXPECT_GE(o.code, 1) << c.args << ": accepted\n" << o.err;
  EXPECT_LT(o.code, 124) << c.args << ": crashed or timed out (" << o.code << ")\n" << o.err;
  EXPECT_EQ(o.err.find("internal error"), std::string::npos) << o.err;
  // Echoed values are shortened: no megabytes of stderr.
  EXPECT_LT(o.err.size(), 4000u) << o.err.substr(0, 4000);
  if (std::getenv("TERRON_HOSTILE_VERBOSE")) std::printf("%s: %s", c.name.c_str(), o.err.c_str());
  for (const auto& w : c.words)
    EXPECT_NE(o.err.find(w), std::string::npos) << "'" << w << "' is not in: " << o.err;
  fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(Battery, Hostile, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// The base files the battery breaks are valid, so each row tests only its break.
TEST(HostileBase, EveryBaseFileIsValid) {
  const std::vector<std::pair<std::string, Files>> bases = {
      {"check s.toml", S(scenario())},
      {"check s.toml", tools_with(good_mesh())},
      {"check l.toml", L(lab())},
      {"check t.toml", tillage_files()},
      {"check c.toml", C(calibration())}};
  for (const auto& [args, files] : bases) {
    const fs::path d = fresh_dir("_base");
    write_files(d, files);
    const Outcome o = run_terron(d, args);
    EXPECT_EQ(o.code, 0) << args << ": " << o.err;
  }
}

TEST(HostileBase, TillageCheckPrintsTheMeshCheck) {
  const fs::path d = fresh_dir("_tillage_check");
  write_files(d, tillage_files());
  ASSERT_EQ(run_terron(d, "check t.toml").code, 0);
  const std::string out = read_text(d / "stdout.txt");
  EXPECT_NE(out.find("triangles; Mesh check:"), std::string::npos) << out;
  EXPECT_EQ(out.find("width 0 m"), std::string::npos) << out;
}

// A broken mesh, soil file or reference calibration is refused by `terron
// check` and by `terron run` (`terron calibrate`) before any expensive work:
// within a second, and with no output folder made.
TEST(HostileBase, BrokenMeshAndSoilRefusedWithinASecond) {
  struct Broken {
    std::string name;
    Files files;
    std::vector<std::string> commands;
    std::string word;
  };
  const std::vector<std::string> s = {"check s.toml", "run -q s.toml -o out"};
  const std::vector<std::string> t = {"check t.toml", "run -q t.toml -o out"};
  const std::vector<std::string> c = {"check c.toml --reference ref.json",
                                      "calibrate c.toml -o out --reference ref.json"};
  Files bad_reference = C(calibration());
  bad_reference["ref.json"] = "[1, 2";
  const std::vector<Broken> broken = {
      {"scenario_empty_mesh", tools_with(""), s, "tool.stl"},
      {"scenario_garbage_mesh", tools_with(kGarbage), s, "tool.stl"},
      {"scenario_degenerate_mesh", tools_with(kDegenerateStl), s, "tool.stl"},
      {"tillage_empty_mesh", T_with("blade.stl", ""), t, "blade.stl"},
      {"tillage_garbage_mesh", T_with("blade.stl", kGarbage), t, "blade.stl"},
      {"tillage_degenerate_mesh", T_with("blade.stl", kDegenerateStl), t, "blade.stl"},
      {"tillage_garbage_soil", T_with("soil.json", "[1, 2"), t, "soil.json"},
      {"tillage_bad_soil", T_with("soil.json", soil_with("density", "-1")), t, "soil.json"},
      {"calibration_garbage_reference", bad_reference, c, "ref.json"}};
  for (const Broken& b : broken)
    for (const std::string& cmd : b.commands) {
      const fs::path d = fresh_dir("_broken_" + b.name);
      write_files(d, b.files);
      const Outcome o = run_terron(d, cmd);
      EXPECT_EQ(o.code, 2) << b.name << ": " << cmd << ": " << o.err;
      EXPECT_LT(o.seconds, 1.0) << b.name << ": " << cmd;
      EXPECT_NE(o.err.find(b.word), std::string::npos) << b.name << ": " << o.err;
      EXPECT_FALSE(fs::exists(d / "out")) << b.name;
      EXPECT_FALSE(fs::exists(d / "out.incomplete")) << b.name;
    }
}

}  // namespace
