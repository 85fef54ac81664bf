// Tools through scenario files and runs: [[tools]] keys are read strictly (unknown keys,
// bad waypoints and motions for missing tools refused), meshes resolve against the
// scenario's folder and are described by `terron check`, broken meshes and a tool moving too
// fast are refused before the run starts, a mesh of suspicious size is warned about; the
// prescribed motion (ramp, waypoints, rotation about the reference point) is what it says;
// a checkpoint stores the tool so that a restart reaches the same bits; history and VTK
// carry the tool.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "geometry/mesh_load.hpp"
#include "io/checkpoint.hpp"
#include "io/scenario.hpp"
#include "run/runner.hpp"
#include "run/setup.hpp"
#include "world_fixtures.hpp"

using namespace terron;
namespace fs = std::filesystem;

namespace {

const std::string kMeshes = std::string(TERRON_SOURCE_DIR) + "/meshes";

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("terron_tool_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A few hundred spheres falling onto a floor, and a blade (meshes/blade_45.stl at 1/5 of its
// size: 40 mm wide) that rests during "fall" and cuts into them during "cut".
std::string tool_scenario(const std::string& tool_extra = "", const std::string& file = "",
                          const std::string& cut_motion =
                              "velocity = [2.0, 0.0, 0.0], ramp_time = 2e-4, "
                              "angular_velocity_deg_s = [0.0, 30.0, 0.0]") {
  return R"(name = "cut"
seed = 3
[simulation]
neighbour_skin = 4e-4
[[materials]]
name = "soil"
damping_normal = 0.3
damping_tangential = 0.3
[[materials]]
name = "steel"
friction_angle_deg = 15.3
cohesion = 5.42e3
[[generate]]
material = "soil"
count = 300
radius_min = 1.0e-3
radius_max = 1.5e-3
region = { type = "box", min = [0.0, -0.012, 0.0], max = [0.03, 0.012, 0.05] }
[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
material = "steel"
[[tools]]
name = "blade"
mesh = ")" +
         (file.empty() ? kMeshes + "/blade_45.stl" : file) + R"("
scale = 0.0002
position = [-0.0003, 0.0, 0.004]
material = "steel"
)" + tool_extra +
         R"(
[[stages]]
name = "fall"
duration = 0.001
[[stages]]
name = "cut"
duration = 0.003
tool_motion = { blade = { )" +
         cut_motion + R"( } }
[output]
history_interval = 0.0005
checkpoint_interval = 0.002
)";
}

std::string error_of(const std::string& text, const std::string& path = "case.toml") {
  try {
    Scenario s = parse_scenario(text, path);
    World w;
    build_world(s, w);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

void write_ascii_stl(const fs::path& p, const std::string& vertex_line) {
  std::ofstream(p) << "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                   << vertex_line << "\nendloop\nendfacet\nendsolid t\n";
}

}  // namespace

TEST(ToolScenario, BladeMeshIsLoadedScaledAndDescribed) {
  const Scenario s = parse_scenario(tool_scenario(), "case.toml");
  ASSERT_EQ(s.tools.size(), 1u);
  EXPECT_EQ(s.tools[0].reference_point, Vec3(-0.0003, 0.0, 0.004)) << "defaults to position";
  World w;
  build_world(s, w);
  ASSERT_EQ(w.tools.size(), 1u);
  const Tool& t = w.tools[0];
  EXPECT_EQ(t.shape->mesh().num_triangles(), 12u);
  EXPECT_TRUE(t.shape->report.closed);
  EXPECT_NEAR(t.shape->report.volume, 120000e-9 * std::pow(0.2, 3), 1e-12);
  EXPECT_NEAR(t.shape->report.bbox_max.y() - t.shape->report.bbox_min.y(), 0.04, 1e-9);
  const std::string text = format_derived(s, w, derive(s, w));
  for (const char* part : {"tool blade", "12 triangles", "closed, volume", "bounding box",
                           "0 faces flipped", "search     grid"})
    EXPECT_TRUE(contains(text, part)) << part << "\n" << text;
}

// meshes/PROVENANCE.md: both generated meshes are closed, outward and need no repair.
TEST(ToolMeshes, CommittedMeshesAreClosedAndNeedNoRepair) {
  for (const auto& [file, triangles, volume_mm3] :
       {std::tuple{"blade_45.stl", 12u, 120000.0}, std::tuple{"chisel_tine.obj", 20u, 176250.0}}) {
    TriangleMesh m = load_mesh(kMeshes + "/" + file,
                               MeshTransform::from_euler_deg(0.001, Vec3::Zero(), Vec3::Zero()));
    const MeshReport r = check_and_repair(m);
    EXPECT_EQ(m.num_triangles(), triangles) << file;
    EXPECT_TRUE(r.closed && r.manifold) << file;
    EXPECT_EQ(r.flipped + r.degenerate_removed + r.duplicates_removed, 0u) << file;
    EXPECT_EQ(r.self_intersections, 0u) << file;
    EXPECT_NEAR(r.volume, volume_mm3 * 1e-9, 1e-6 * volume_mm3 * 1e-9) << file;
  }
}

TEST(ToolScenario, MeshPathIsRelativeToTheScenarioAndBrokenMeshesAreRefusedByName) {
  const fs::path d = temp_dir("paths");
  fs::create_directories(d / "sub");
  write_ascii_stl(d / "sub" / "tri.stl", "vertex 0 1 0");
  write_ascii_stl(d / "sub" / "nan.stl", "vertex 0 nan 0");
  std::ofstream(d / "sub" / "empty.stl");
  const std::string scenario = (d / "s.toml").string();
  EXPECT_EQ(error_of(tool_scenario("", "sub/tri.stl"), scenario), "");
  for (const auto& [file, reason] :
       {std::pair{"sub/missing.stl", "not found"}, std::pair{"sub/empty.stl", "empty"},
        std::pair{"sub/nan.stl", "not finite"}}) {
    const std::string msg = error_of(tool_scenario("", file), scenario);
    EXPECT_TRUE(contains(msg, (d / file).string()) && contains(msg, reason) &&
                contains(msg, "'blade'"))
        << msg;
  }
  fs::remove_all(d);
}

TEST(ToolScenario, UnknownKeysAndBadValuesAreRefused) {
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {tool_scenario("sclae = 2.0"), "unknown key 'sclae' in [tools]"},
      {tool_scenario("search = \"bvh\""), "allowed: \"grid\" (default) or \"fcl\""},
      {tool_scenario("scale = -1.0"), "scale"},
      {tool_scenario("velocity = [1.0, 0.0, 0.0]\nwaypoints = [[0.1, 0.0, 0.0, 0.0]]"), "not both"},
      {tool_scenario("waypoints = [[0.2, 0.0, 0.0, 0.0], [0.1, 0.0, 0.0, 0.0]]"),
       "strictly increasing"},
      {tool_scenario("waypoints = [[0.2, 0.0, 0.0]]"), "[t, x, y, z]"},
      {tool_scenario("waypoints = [[0.0, 1.0, 0.0, 0.0]]"), "waypoint at t = 0"},
      {tool_scenario("", "", "velocity = [1.0, 0.0, 0.0], speed = 2.0"),
       "unknown key 'speed' in [stages.tool_motion.blade]"},
      {tool_scenario("material = \"clay\""), "material"},
  };
  for (const Case& c : cases) {
    const std::string msg = error_of(c.text);
    EXPECT_TRUE(contains(msg, c.expect)) << "expected '" << c.expect << "' in: " << msg;
  }
  std::string other = tool_scenario();
  other.replace(other.find("tool_motion = { blade"), 21, "tool_motion = { spade");
  EXPECT_TRUE(contains(error_of(other), "unknown key 'spade'")) << error_of(other);
  std::string clash = tool_scenario();
  clash.replace(clash.find("name = \"blade\""), 14, "name = \"floor\"");
  EXPECT_TRUE(contains(error_of(clash), "a wall has this name")) << error_of(clash);
}

TEST(ToolScenario, AToolMovingTooFastIsRefusedBeforeTheRunStarts) {
  const std::string msg = error_of(tool_scenario("", "", "velocity = [200.0, 0.0, 0.0]"));
  EXPECT_TRUE(contains(msg, "tool 'blade'") && contains(msg, "200 m/s") &&
              contains(msg, "0.1 r_min per time step") && contains(msg, "stage 'cut'"))
      << msg;
  // Rotation counts at the fastest point: 2000 deg/s at ~21 mm from the reference point.
  const std::string spin = error_of(tool_scenario("angular_velocity_deg_s = [0.0, 0.0, 2e5]"));
  EXPECT_TRUE(contains(spin, "tool 'blade'") && contains(spin, "rad/s")) << spin;
}

TEST(ToolScenario, AMeshOfSuspiciousSizeIsWarnedAbout) {
  std::string text = tool_scenario();
  text.replace(text.find("scale = 0.0002"), 14, "scale = 0.000001");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(error_of(text), "");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(contains(err, "blade_45.stl") && contains(err, "less than 2 particle radii") &&
              contains(err, "unit mistake"))
      << err;
}

TEST(ToolMotion, RampWaypointsAndRotationAboutTheReferencePoint) {
  const auto shape = make_tool_shape(make_box_mesh(Vec3(0, 0, 0), Vec3(0.01, 0.01, 0.01)),
                                     MeshSearchKind::kGrid, 1e-3);
  const double dt = 1e-5;
  {  // Linear ramp over 1 ms at 1 m/s: 2.5 mm after 3 ms.
    Tool t = make_tool("t", shape, 0, Vec3::Zero());
    ToolMotion m;
    m.velocity = Vec3(1, 0, 0);
    m.ramp_time = 1e-3;
    t.set_motion(m, 0.0);
    for (int k = 0; k < 300; ++k) t.advance(k * dt, dt);
    EXPECT_NEAR(t.reference.x(), 2.5e-3, 1e-15);
  }
  {  // Waypoints: on the path at every step, stopping at the last.
    Tool t = make_tool("t", shape, 0, Vec3(0.001, 0, 0));
    ToolMotion m;
    m.waypoints = {{1e-3, Vec3(0.011, 0, 0)}, {2e-3, Vec3(0.011, 0.02, 0)}};
    t.set_motion(m, 0.0);
    for (int k = 0; k < 150; ++k) t.advance(k * dt, dt);
    EXPECT_LE((t.reference - Vec3(0.011, 0.01, 0)).norm(), 1e-15);
    EXPECT_LE((t.velocity - Vec3(0, 20, 0)).norm(), 1e-9);
    for (int k = 150; k < 300; ++k) t.advance(k * dt, dt);
    EXPECT_EQ(t.reference, Vec3(0.011, 0.02, 0));
    EXPECT_EQ(t.velocity, Vec3::Zero());
  }
  {  // A quarter turn about z through the reference point while it moves along x.
    const Vec3 ref(0.005, 0.005, 0.005);
    Tool t = make_tool("t", shape, 0, ref);
    ToolMotion m;
    m.velocity = Vec3(0.5, 0, 0);
    m.angular_velocity = Vec3(0, 0, M_PI / 2 / 1e-3);
    t.set_motion(m, 0.0);
    Tool t0 = t;
    t0.update_pose();
    double bound_ok = 1;
    for (int k = 0; k < 100; ++k) {
      t.advance(k * dt, dt);
      double moved = 0;
      for (const Vec3& v : shape->mesh().vertices)
        moved = std::max(moved, (t.pose.to_world(v) - t0.pose.to_world(v)).norm());
      if (moved > t.displacement_since_build() * (1 + 1e-12)) bound_ok = 0;
    }
    EXPECT_EQ(bound_ok, 1) << "displacement_since_build must bound every vertex's motion";
    const Vec3 moved_ref = ref + Vec3(0.5e-3, 0, 0);
    EXPECT_LE((t.reference - moved_ref).norm(), 1e-15);
    // Body point ref + (a, 0, 0) now sits at ref' + (0, a, 0).
    EXPECT_LE((t.pose.to_world(ref + Vec3(0.005, 0, 0)) - (moved_ref + Vec3(0, 0.005, 0))).norm(),
              1e-12);
    EXPECT_LE((t.point_velocity(moved_ref + Vec3(0, 0.005, 0)) -
               Vec3(0.5 - M_PI / 2 / 1e-3 * 0.005, 0, 0))
                  .norm(),
              1e-9);
  }
}

// A stage's path starts where the tool is at the stage start; its first leg's speed can only
// be known then, and is checked then.
TEST(ToolScenario, StageWaypointsStartFromTheToolAndTheirFirstLegIsChecked) {
  const Scenario s = parse_scenario(
      tool_scenario("", "",
                    "waypoints = [[0.001, 0.0017, 0.0, 0.004], [0.002, 0.0017, 0.0, 0.005]]"),
      "case.toml");
  World w;
  build_world(s, w);
  apply_stage_start(s, 1, w);
  const auto n = std::int64_t(std::ceil(0.0015 / w.dt));
  for (std::int64_t k = 0; k < n; ++k) w.step();
  const double f = (w.time - 0.001) / 0.001;  // along the second leg
  EXPECT_LE((w.tools[0].reference - Vec3(0.0017, 0.0, 0.004 + f * 0.001)).norm(), 1e-12);
  EXPECT_LE((w.tools[0].velocity - Vec3(0, 0, 1.0)).norm(), 1e-9);

  const Scenario fast = parse_scenario(
      tool_scenario("", "", "waypoints = [[1e-5, 0.5, 0.0, 0.004], [1.0, 0.5, 0.0, 0.004]]"),
      "case.toml");
  World v;
  build_world(fast, v);  // the listed legs alone are slow enough
  try {
    apply_stage_start(fast, 1, v);
    ADD_FAILURE() << "a first leg of 0.5 m in 10 us was accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "tool 'blade'") && contains(e.what(), "stage 'cut'"))
        << e.what();
  }
}

TEST(ToolCheckpoint, RestartWithAMovingToolReachesTheSameBits) {
  const std::string path = (temp_dir("ckpt") / "c.h5").string();
  const Scenario s = parse_scenario(tool_scenario(), "case.toml");
  auto fresh = [&] {
    World w;
    build_world(s, w);
    apply_stage_start(s, 1, w);  // the cutting motion from t = 0
    return w;
  };
  World reference = fresh();
  reference.run_steps(3000);
  World first = fresh();
  first.run_steps(1500);
  ASSERT_GT(first.tools[0].contacts, 0u) << "the blade should touch the spheres by then";
  ASSERT_GT(first.tools[0].hist_key.size(), 0u);
  const RunState rs_saved;
  save_checkpoint(path, first, rs_saved, s.hash);
  World second = fresh();
  RunState rs;
  load_checkpoint(path, second, rs, s.hash);
  EXPECT_EQ(second.state_hash(), first.state_hash());
  second.run_steps(1500);
  EXPECT_EQ(second.state_hash(), reference.state_hash());
  EXPECT_EQ(second.tools[0].force, reference.tools[0].force);
  EXPECT_EQ(second.tools[0].torque, reference.tools[0].torque);
  EXPECT_EQ(std::memcmp(second.tools[0].orientation.coeffs().data(),
                        reference.tools[0].orientation.coeffs().data(), 4 * sizeof(double)),
            0);
  EXPECT_GT(reference.tools[0].force.norm(), 0.0);
  // A tool renamed in the scenario is refused, naming both.
  World renamed = fresh();
  renamed.tools[0].name = "tine";
  try {
    load_checkpoint(path, renamed, rs, s.hash);
    ADD_FAILURE() << "a checkpoint of another tool was accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "'blade'") && contains(e.what(), "'tine'")) << e.what();
  }
}

TEST(ToolCli, HistoryVtkAndRestartCarryTheTool) {
  const fs::path d = temp_dir("cli");
  std::ofstream(d / "s.toml") << tool_scenario();
  const std::string s = (d / "s.toml").string();
  auto run = [&](const std::string& args) {
    const std::string cmd = std::string(TERRON_BINARY) + " " + args + " > /dev/null 2>&1";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  ASSERT_EQ(run("run -q " + s + " -o " + (d / "full").string()), 0);
  std::ifstream h(d / "full" / "history.csv");
  std::string header;
  std::getline(h, header);
  for (const char* col : {"blade_x_m", "blade_fx_N", "blade_fz_N", "blade_tx_Nm", "blade_tz_Nm"})
    EXPECT_TRUE(contains(header, col)) << header;
  bool vtk_blade = false;
  for (const auto& e : fs::directory_iterator(d / "full" / "vtk"))
    vtk_blade |= contains(e.path().filename().string(), "blade");
  EXPECT_TRUE(vtk_blade);
  std::ifstream pvd(d / "full" / "vtk" / "cut.pvd");
  const std::string series((std::istreambuf_iterator<char>(pvd)), {});
  EXPECT_TRUE(contains(series, "name=\"blade\"")) << series;

  ASSERT_EQ(run("run -q " + s + " -o " + (d / "part").string() + " --stop-after 0.0025"), 4);
  fs::copy_file(d / "part.incomplete" / "checkpoint.h5", d / "saved.h5");
  ASSERT_EQ(run("run -q " + s + " -o " + (d / "rest").string() + " --restart " +
                (d / "saved.h5").string()),
            0);
  auto summary = [&](const char* dir) {
    std::ifstream in(d / dir / "summary.json");
    return nlohmann::json::parse(in);
  };
  const auto full = summary("full"), rest = summary("rest");
  EXPECT_EQ(full["state_hash"], rest["state_hash"]);
  EXPECT_EQ(full["tools"][0]["force_N"], rest["tools"][0]["force_N"]);
  EXPECT_GT(full["tools"][0]["reference_point_m"][0].get<double>(), 0.005);
  fs::remove_all(d);
}
