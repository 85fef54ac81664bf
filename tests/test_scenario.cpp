// Scenario files: every mistake is refused with the file, the line, the key,
// the value and what is allowed; valid files build the world they describe.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/scenario.hpp"
#include "scenario_text.hpp"
#include "run/setup.hpp"

using namespace terron;
using namespace terron::testing;

static std::string error_of(const std::string& text) {
  try {
    Scenario s = parse_scenario(text, "case.toml");
    World w;
    build_world(s, w);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

static int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  return 1 + int(std::count(text.begin(), text.begin() + pos, '\n'));
}

static void replace(std::string& s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  ASSERT_NE(p, std::string::npos) << from;
  s.replace(p, from.size(), to);
}

TEST(Scenario, ValidFileBuildsWhatItSays) {
  Scenario s = parse_scenario(small_scenario(400), "case.toml");
  World w;
  build_world(s, w);
  EXPECT_EQ(w.p.size(), 400u);
  EXPECT_EQ(w.walls.size(), 2u);
  EXPECT_EQ(s.stages.size(), 2u);
  for (double r : w.p.r) {
    EXPECT_GE(r, 1.0e-3);
    EXPECT_LE(r, 1.5e-3);
  }
  for (const auto& x : w.p.x) EXPECT_LE(std::hypot(x.x(), x.y()), 0.02 - 1.5e-3 + 1e-12);
  EXPECT_NEAR(w.dt, 0.2 * w.critical_time_step(), 1e-20);
}

TEST(Scenario, UnknownKeysAreRejectedWithFileLineAndKey) {
  struct Case {
    std::string from, to, key, section;
  };
  const std::vector<Case> cases = {
      {"seed = 7", "seed = 7\nsed = 3", "sed", "top level"},
      {"gravity = [", "gravty = [0.0, 0.0, -9.81]\ngravity = [", "gravty", "[simulation]"},
      {"poisson_ratio = 0.28", "poisson_ratio = 0.28\npoison_ratio = 0.3", "poison_ratio",
       "[materials]"},
      {"duration = 0.004", "duration = 0.004\nduraton = 1.0", "duraton", "[stages]"},
      {"radius = 0.02, height", "radius = 0.02, heigth = 1.0, height", "heigth",
       "[generate.region]"},
  };
  for (const auto& c : cases) {
    std::string text = small_scenario();
    replace(text, c.from, c.to);
    const std::string msg = error_of(text);
    EXPECT_NE(msg.find("case.toml:" + std::to_string(line_of(text, c.key + " ="))),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("unknown key '" + c.key + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.section), std::string::npos) << msg;
  }
}

TEST(Scenario, PhysicallyInvalidValuesAreRefusedWithWhatIsAllowed) {
  struct Case {
    std::string from, to, expect;
  };
  const std::vector<Case> cases = {
      {"poisson_ratio = 0.28", "poisson_ratio = 0.4",
       "k_s = k_n (1 - 2.65 nu)/(1 + nu) = -0.0428571 k_n, not > 0"},
      {"poisson_ratio = 0.28", "poisson_ratio = 0.4", "allowed: -1 < nu < 0.377"},
      {"radius_min = 1.0e-3", "radius_min = -1.0e-3", "radius_min = -0.001: must be > 0 m"},
      {"friction_angle_deg = 20.0", "friction_angle_deg = 90.0", "allowed: 0 <= angle < 90"},
      {"damping_normal = 0.3", "damping_normal = -0.1", "allowed: 0 <= beta < 1"},
      {"neighbour_skin = 4e-4", "neighbour_skin = 4e-4\ntime_step = 1e-3",
       "above the stability limit"},
      {"cohesion = \"bond\"", "cohesion = \"glue\"", "allowed: none, contact, bond"},
      {"material = \"soil\"\ncount", "material = \"clay\"\ncount", "known: soil"},
      {"count = 400", "count = 400000", "holds only"},
      {"seed = 7", "seed = 7\n[oops", "not valid TOML"},
      {"shape = \"cylinder\"", "shape = \"cone\"", "allowed: \"plane\" or \"cylinder\""},
  };
  for (const auto& c : cases) {
    std::string text = small_scenario();
    replace(text, c.from, c.to);
    const std::string msg = error_of(text);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "for " << c.to << " got: " << msg;
    EXPECT_EQ(msg.rfind("case.toml", 0), 0u) << msg;  // names the file first
  }
}

TEST(Scenario, MissingFileIsNamed) {
  try {
    read_scenario("/nonexistent/dir/s.toml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/s.toml"), std::string::npos);
  }
}

TEST(Scenario, StiffnessTimesHundredIsRefusedAtTheOldStepAndStableAtItsOwn) {
  Scenario s = parse_scenario(small_scenario(), "case.toml");
  World w;
  build_world(s, w);
  const double dt_default = w.dt;
  std::string text = small_scenario();
  replace(text, "youngs_modulus = 53.9e6", "youngs_modulus = 53.9e8");
  replace(text, "neighbour_skin = 4e-4",
          "neighbour_skin = 4e-4\ntime_step = " + std::to_string(dt_default));
  EXPECT_NE(error_of(text).find("above the stability limit"), std::string::npos);
  // Critical step scales as 1/sqrt(k): 100x stiffer, 10x shorter.
  std::string auto_dt = small_scenario();
  replace(auto_dt, "youngs_modulus = 53.9e6", "youngs_modulus = 53.9e8");
  Scenario s2 = parse_scenario(auto_dt, "case.toml");
  World w2;
  build_world(s2, w2);
  EXPECT_NEAR(w2.dt, dt_default / 10, 1e-9 * dt_default);
}
