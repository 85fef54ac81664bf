// [output] beds end to end on a bin of a few hundred grains: the pass runs on
// each bed (seeds seed, seed + 1, ...), and summary.json's mean over beds and
// its standard error are the beds' own drafts' mean and sd / sqrt(n),
// recomputed here from the per-bed drafts it lists.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "scenario_text.hpp"

namespace fs = std::filesystem;

namespace {

int run_terron(const std::string& args) {
  const std::string cmd = std::string(TERRON_BINARY) + " " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

nlohmann::json run_tiny(const fs::path& dir, int beds) {
  std::ofstream(dir / "till.toml")
      << terron::testing::tiny_tillage(4, "beds = " + std::to_string(beds) + "\n");
  const fs::path out = dir / "out";
  EXPECT_EQ(run_terron("run -q " + (dir / "till.toml").string() + " -o " + out.string() +
                       " --force --threads 1"),
            0);
  std::ifstream in(out / "summary.json");
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(TillageBeds, MeanOverBedsIsThePerBedDraftsMeanWithTheirSpread) {
  const fs::path d = fs::temp_directory_path() / "terron_tillage_beds";
  fs::remove_all(d);
  fs::create_directories(d);
  const nlohmann::json j = run_tiny(d, 3);
  ASSERT_TRUE(j.contains("beds")) << j.dump(1);
  const nlohmann::json& b = j["beds"];
  ASSERT_EQ(b["count"], 3);
  ASSERT_EQ(b["per_bed"].size(), 3u);
  double sum = 0;
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(b["per_bed"][k]["seed"], 4 + k);
    EXPECT_FALSE(b["per_bed"][k]["reused"].get<bool>());
    sum += b["per_bed"][k]["draft_mean_N"].get<double>();
  }
  // The first bed is the one of the main pass.
  EXPECT_EQ(b["per_bed"][0]["draft_mean_N"].get<double>(), j["dem"]["draft_mean_N"].get<double>());
  // Different seeds, different packings: the drafts differ.
  EXPECT_NE(b["per_bed"][0]["draft_mean_N"], b["per_bed"][1]["draft_mean_N"]);
  EXPECT_NE(b["per_bed"][1]["draft_mean_N"], b["per_bed"][2]["draft_mean_N"]);
  const double mean = sum / 3;
  double ss = 0;
  for (int k = 0; k < 3; ++k)
    ss += std::pow(b["per_bed"][k]["draft_mean_N"].get<double>() - mean, 2);
  const double se = std::sqrt(ss / 2) / std::sqrt(3.0);
  EXPECT_NEAR(b["draft_mean_N"].get<double>(), mean, 1e-9 * std::abs(mean));
  EXPECT_NEAR(b["draft_standard_error_N"].get<double>(), se, 1e-9 * se);
  EXPECT_NEAR(b["draft_interval_90_N"][1].get<double>() - mean, 2.920 * se, 1e-6 * se);  // t_95(2)
  EXPECT_NEAR(b["dem_over_reference"].get<double>(), mean / j["reference"]["draft_N"].get<double>(),
              1e-12);

  // Again: every bed is reused from the cache, with the same drafts to the bit.
  const nlohmann::json again = run_tiny(d, 3);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(again["beds"]["per_bed"][k]["reused"].get<bool>());
    EXPECT_EQ(again["beds"]["per_bed"][k]["draft_mean_N"], b["per_bed"][k]["draft_mean_N"]);
  }
  // One bed: no beds block, the main pass as before.
  EXPECT_FALSE(run_tiny(d, 1).contains("beds"));
  fs::remove_all(d);
}
