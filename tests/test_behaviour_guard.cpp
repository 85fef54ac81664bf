// A guard for refactoring, not a physics reference: every shipped file passes
// `terron check`, and short runs from the shipped files (a scenario's first
// steps, the calibration's specimens deposited briefly, small bins of the
// tillage files' soil) must give the
// state hashes recorded before the code was reorganised. A change that alters
// physics on purpose re-records them (TERRON_RECORD_HASHES=1 writes
// tests/behaviour_hashes.json) and says why in its commit. Hashes of floating
// point states depend on the compiler and the CPU's instructions
// (-march=native, FMA contraction), so they are compared only on the machine
// kind they were recorded on; elsewhere the test is skipped and says so.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "calibrate/calibration_file.hpp"
#include "tillage/soil_bin.hpp"
#include "tillage/tillage_file.hpp"
#include "io/scenario.hpp"
#include "lab/specimen.hpp"
#include "run/setup.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource = TERRON_SOURCE_DIR;
const fs::path kRecord = kSource / "tests" / "behaviour_hashes.json";

std::string hex(std::uint64_t h) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
  return buf;
}

// The compiler and the CPU's model and vector extensions: what the bits depend on.
std::string machine_fingerprint() {
  std::ifstream in("/proc/cpuinfo");
  std::string model, flags;
  for (std::string line; std::getline(in, line);) {
    if (model.empty() && line.rfind("model name", 0) == 0) model = line.substr(line.find(':') + 2);
    if (flags.empty() && line.rfind("flags", 0) == 0) flags = line;
  }
  std::string ext;
  for (const char* f : {" fma", " avx2", " avx512f", " avx512vl"})
    if (flags.find(std::string(f) + " ") != std::string::npos) ext += f;
  return std::string("gcc ") + __VERSION__ + " | " + model + " |" + ext;
}

std::string check_text(const fs::path& file) {
  const fs::path out = fs::temp_directory_path() / "terron_guard_check.txt";
  const std::string cmd =
      std::string(TERRON_BINARY) + " check " + file.string() + " > " + out.string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << file;
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  // Paths differ between checkouts; the rest must not.
  for (std::size_t p; (p = text.find(kSource.string())) != std::string::npos;)
    text.replace(p, kSource.string().size(), "<src>");
  return text;
}

std::map<std::string, std::string> current_hashes() {
  std::map<std::string, std::string> h;
  // Every shipped file must still be valid (its check text is the readers' business: it may
  // grow, so it is not hashed).
  for (const auto& e : fs::directory_iterator(kSource / "scenarios"))
    if (e.path().extension() == ".toml") check_text(e.path());
  {
    const terron::Scenario s = terron::read_scenario((kSource / "scenarios/settle_mould.toml").string());
    terron::World w;
    terron::build_world(s, w);
    for (int k = 0; k < 300; ++k) w.step();
    h["run settle_mould.toml 300 steps"] = hex(w.state_hash());
  }
  const terron::CalibrationSpec cal =
      terron::read_calibration_file((kSource / "scenarios/calibration_table1.toml").string());
  for (auto [name, spec] : {std::pair{"shear", cal.shear_specimen},
                            std::pair{"compression", cal.compression_specimen}}) {
    spec.settle_max_time = 4e-3;  // a short deposition: generation, first contacts, bonds
    terron::SpecimenReport rep;
    const terron::World w = terron::make_specimen(spec, rep);
    h[std::string("calibration_table1.toml ") + name + " specimen, 4 ms"] = hex(w.state_hash());
  }
  for (const char* file : {"tillage_blade45.toml", "tillage_tine.toml"}) {
    terron::TillageSpec t = terron::read_tillage_file((kSource / "scenarios" / file).string());
    // A small bin of the file's soil: seeding, the fall and the bonds, in seconds.
    t.bin_length = 0.05, t.bin_width = 0.03, t.soil_depth = 0.015;
    t.settle_kinetic_ratio = 1e30;  // stop at the first look after the fall
    t.progress = false;
    terron::SoilBinReport rep;
    h[std::string(file) + " small bin"] = hex(terron::make_soil_bin(t, rep).state_hash());
  }
  return h;
}

}  // namespace

TEST(BehaviourGuard, ShippedFilesGiveTheRecordedHashes) {
  const auto now = current_hashes();
  const std::string fingerprint = machine_fingerprint();
  if (std::getenv("TERRON_RECORD_HASHES")) {
    nlohmann::json j;
    j["fingerprint"] = fingerprint;
    j["hashes"] = now;
    std::ofstream(kRecord) << j.dump(2) << "\n";
    GTEST_SKIP() << "recorded " << now.size() << " hashes in " << kRecord;
  }
  std::ifstream in(kRecord);
  ASSERT_TRUE(in) << kRecord << " is missing: record it with TERRON_RECORD_HASHES=1";
  const nlohmann::json j = nlohmann::json::parse(in);
  if (j["fingerprint"] != fingerprint)
    GTEST_SKIP() << "hashes recorded on '" << j["fingerprint"].get<std::string>()
                 << "', this is '" << fingerprint << "': floating point bits differ by machine";
  const auto recorded = j["hashes"].get<std::map<std::string, std::string>>();
  for (const auto& [what, hash] : recorded) {
    auto it = now.find(what);
    ASSERT_NE(it, now.end()) << what << " is no longer computed";
    EXPECT_EQ(it->second, hash) << what;
  }
  EXPECT_EQ(now.size(), recorded.size()) << "a shipped file was added: record the hashes again";
}
