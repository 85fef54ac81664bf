// Checkpoints: a run restarted from a checkpoint reaches the same bits as an
// uninterrupted one; save/load gives back every array exactly (also empty
// ones); damaged, foreign and mismatched files are refused with a message that
// names the file; and saving never destroys the last good checkpoint.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/checked_file.hpp"
#include "io/checkpoint.hpp"
#include "world_fixtures.hpp"

using namespace terron;
using namespace terron::testing;
namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kScenarioHash = 0x5eed5eed12345678ull;
constexpr std::int64_t kSettleSteps = 12000;

// A few hundred polydisperse bonded spheres in a box of five fixed planes with
// a servo-driven lid that also slides sideways, so that particle-particle and
// particle-wall history, bonds, servo state and reordering rebuilds all exist.
// Deterministic: calling it twice gives the same world, bit for bit.
World box_world() {
  Material grain = soil(30, 0.2);
  grain.tensile_strength = 50e3;
  grain.cohesion = 20e3;
  Material steel = soil(20, 0.2);
  steel.name = "steel";
  World w;
  w.materials = {grain, steel};
  w.model.cohesion = CohesionModel::bond;
  w.gravity = Vec3(0, 0, -9.81);
  w.local_damping = 0.1;
  w.reorder_on_build = true;
  w.nl.skin = 2e-4;

  const double side = 19e-3, spacing = 3.1e-3, lid = 25e-3;
  Rng setup_rng(42);
  std::uint32_t id = 0;
  for (int layer = 0; layer < 8; ++layer)
    for (int iy = 0; iy < 6; ++iy)
      for (int ix = 0; ix < 6; ++ix) {
        const Vec3 x(1.7e-3 + ix * spacing + setup_rng.uniform(-5e-5, 5e-5),
                     1.7e-3 + iy * spacing + setup_rng.uniform(-5e-5, 5e-5),
                     1.6e-3 + layer * spacing);
        const double r = setup_rng.uniform(1.0e-3, 1.5e-3);
        w.p.add(id, x, r, grain.density, 0);
        w.p.v.back() = Vec3(setup_rng.uniform(-0.05, 0.05), setup_rng.uniform(-0.05, 0.05),
                            -0.5 + setup_rng.uniform(-0.05, 0.05));
        ++id;
      }

  auto plane = [](const char* name, Vec3 origin, Vec3 normal) {
    Wall wall;
    wall.name = name;
    wall.shape = WallShape::plane;
    wall.origin = origin;
    wall.normal = normal;
    wall.material = 1;
    return wall;
  };
  w.walls = {plane("floor", Vec3(0, 0, 0), Vec3::UnitZ()),
             plane("x_min", Vec3(0, 0, 0), Vec3::UnitX()),
             plane("x_max", Vec3(side, 0, 0), -Vec3::UnitX()),
             plane("y_min", Vec3(0, 0, 0), Vec3::UnitY()),
             plane("y_max", Vec3(0, side, 0), -Vec3::UnitY()),
             plane("lid", Vec3(0, 0, lid), -Vec3::UnitZ())};
  Servo servo;
  servo.wall = 5;
  servo.target_force = 0.2;
  servo.gain = 0.1;
  servo.max_speed = 0.3;
  servo.fixed_velocity = Vec3(5e-3, 0, 0);
  w.servos = {servo};
  w.rng.reseed(7);
  w.prepare();
  w.dt = 0.2 * w.critical_time_step();
  return w;
}

// Settles the box and bonds the touching pairs, as a scenario's first stage
// would. Computed once: a copy of a World continues exactly as the original.
World settled_box_world() {
  static const World settled = [] {
    World w = box_world();
    w.run_steps(kSettleSteps);
    w.form_bonds();
    return w;
  }();
  return settled;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

#define EXPECT_SAME_BITS(a, b, field) EXPECT_TRUE(same_bits(a.field, b.field)) << #field

// Every quantity a checkpoint stores, compared bit for bit.
void expect_same_world(const World& a, const World& b) {
  EXPECT_SAME_BITS(a, b, p.id);
  EXPECT_SAME_BITS(a, b, p.x);
  EXPECT_SAME_BITS(a, b, p.v);
  EXPECT_SAME_BITS(a, b, p.w);
  EXPECT_SAME_BITS(a, b, p.f);
  EXPECT_SAME_BITS(a, b, p.t);
  EXPECT_SAME_BITS(a, b, p.r);
  EXPECT_SAME_BITS(a, b, p.m);
  EXPECT_SAME_BITS(a, b, p.inv_m);
  EXPECT_SAME_BITS(a, b, p.inv_I);
  EXPECT_SAME_BITS(a, b, p.material);
  EXPECT_SAME_BITS(a, b, p.mobility);
  EXPECT_SAME_BITS(a, b, nl.pi);
  EXPECT_SAME_BITS(a, b, nl.pj);
  EXPECT_SAME_BITS(a, b, nl.history.shear);
  EXPECT_SAME_BITS(a, b, nl.history.flags);
  EXPECT_SAME_BITS(a, b, nl.history.delta0);
  EXPECT_SAME_BITS(a, b, nl.history.bond_damage);
  EXPECT_SAME_BITS(a, b, nl.x_ref);
  EXPECT_SAME_BITS(a, b, nl.skin);
  EXPECT_EQ(a.nl.builds, b.nl.builds);
  EXPECT_EQ(a.nl.bonds_lost_to_stretch, b.nl.bonds_lost_to_stretch);
  EXPECT_SAME_BITS(a, b, dt);
  EXPECT_SAME_BITS(a, b, time);
  EXPECT_EQ(a.step_count, b.step_count);
  EXPECT_SAME_BITS(a, b, local_damping);
  EXPECT_SAME_BITS(a, b, gravity);
  EXPECT_EQ(a.last_build_step_, b.last_build_step_);
  EXPECT_EQ(a.reorder_on_build, b.reorder_on_build);
  EXPECT_EQ(a.rng.state, b.rng.state);
  EXPECT_SAME_BITS(a, b, active_);
  ASSERT_EQ(a.servos.size(), b.servos.size());
  for (std::size_t k = 0; k < a.servos.size(); ++k) {
    SCOPED_TRACE("servo " + std::to_string(k));
    EXPECT_EQ(a.servos[k].wall, b.servos[k].wall);
    EXPECT_SAME_BITS(a, b, servos[k].target_force);
    EXPECT_SAME_BITS(a, b, servos[k].gain);
    EXPECT_SAME_BITS(a, b, servos[k].max_speed);
    EXPECT_SAME_BITS(a, b, servos[k].fixed_velocity);
  }
  ASSERT_EQ(a.walls.size(), b.walls.size());
  for (std::size_t k = 0; k < a.walls.size(); ++k) {
    SCOPED_TRACE("wall " + a.walls[k].name);
    EXPECT_EQ(a.walls[k].name, b.walls[k].name);
    EXPECT_EQ(a.walls[k].shape, b.walls[k].shape);
    EXPECT_SAME_BITS(a, b, walls[k].origin);
    EXPECT_SAME_BITS(a, b, walls[k].normal);
    EXPECT_SAME_BITS(a, b, walls[k].u_axis);
    EXPECT_SAME_BITS(a, b, walls[k].half_u);
    EXPECT_SAME_BITS(a, b, walls[k].half_v);
    EXPECT_SAME_BITS(a, b, walls[k].radius);
    EXPECT_SAME_BITS(a, b, walls[k].length);
    EXPECT_EQ(a.walls[k].material, b.walls[k].material);
    EXPECT_EQ(a.walls[k].active, b.walls[k].active);
    EXPECT_SAME_BITS(a, b, walls[k].velocity);
    EXPECT_SAME_BITS(a, b, walls[k].force);
    EXPECT_SAME_BITS(a, b, walls[k].contact_stiffness);
    EXPECT_SAME_BITS(a, b, walls[k].displacement_since_build);
    EXPECT_SAME_BITS(a, b, walls[k].cand);
    EXPECT_SAME_BITS(a, b, walls[k].shear);
    EXPECT_SAME_BITS(a, b, walls[k].flags);
  }
}

void expect_same_run_state(const RunState& a, const RunState& b) {
  EXPECT_EQ(a.stage, b.stage);
  EXPECT_SAME_BITS(a, b, stage_start_time);
  EXPECT_EQ(a.stage_start_step, b.stage_start_step);
  EXPECT_EQ(a.stage_actions_done, b.stage_actions_done);
  EXPECT_EQ(a.vtk_frames, b.vtk_frames);
  EXPECT_SAME_BITS(a, b, next_vtk_time);
  EXPECT_SAME_BITS(a, b, next_history_time);
  EXPECT_SAME_BITS(a, b, next_checkpoint_time);
}

RunState some_run_state() {
  RunState rs;
  rs.stage = 2;
  rs.stage_start_time = 1.25e-3;
  rs.stage_start_step = 1234;
  rs.stage_actions_done = 1;
  rs.vtk_frames = 17;
  rs.next_vtk_time = 0.1 + 1e-17;
  rs.next_history_time = 3.0 / 7.0;
  rs.next_checkpoint_time = 2.0 / 3.0;
  return rs;
}

// The message of the Error load_checkpoint throws, or "" when it throws none.
std::string load_error(const std::string& path, World& w, std::uint64_t hash = kScenarioHash) {
  RunState rs;
  try {
    load_checkpoint(path, w, rs, hash);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Each test gets its own directory under the system temp dir, removed afterwards.
class Checkpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("terron_checkpoint_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    // Every HDF5 file and object the checkpoint code opened was closed, on the
    // refusal paths too.
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// A settled world saved part way through the test run, shared by the refusal tests.
std::string save_settled(const std::string& path) {
  const World w = settled_box_world();
  save_checkpoint(path, w, some_run_state(), kScenarioHash);
  return path;
}

}  // namespace

TEST_F(Checkpoint, RestartReachesTheSameBitsAsAnUninterruptedRun) {
  constexpr std::int64_t kSteps = 8000;
  World reference = settled_box_world();
  ASSERT_GT(reference.bond_count(), 100u) << "the test needs bonds in the packing";
  reference.run_steps(kSteps);

  // Interrupted half way, at a step where the lid presses on the grains: the
  // servo's next move then depends on the stored wall force and stiffness.
  World first = settled_box_world();
  first.run_steps(kSteps / 2);
  std::int64_t done = kSteps / 2;
  while (first.walls[5].contact_stiffness == 0.0 && done < kSteps - 1000) {
    first.step();
    ++done;
  }
  ASSERT_GT(first.walls[5].contact_stiffness, 0.0) << "the servo never pressed the lid";
  const std::size_t builds_at_save = first.nl.builds;
  const std::string path = file("interrupted.h5");
  const RunState rs_saved = some_run_state();
  save_checkpoint(path, first, rs_saved, kScenarioHash);

  auto restarted = [&](void (*tamper)(World&)) {
    World w = box_world();  // the scenario's setup, never stepped
    RunState rs;
    load_checkpoint(path, w, rs, kScenarioHash);
    expect_same_run_state(rs, rs_saved);
    if (tamper) tamper(w);
    w.run_steps(kSteps - done);
    return w;
  };
  const World second = restarted(nullptr);

  // The second part must rebuild the list (reordering the particles) and keep
  // bonds and wall contacts, or the test proves little.
  EXPECT_GT(reference.nl.builds, builds_at_save);
  EXPECT_GT(reference.bond_count(), 0u);
  EXPECT_GT(reference.walls[0].cand.size(), 0u);

  EXPECT_EQ(second.state_hash(), reference.state_hash());
  EXPECT_EQ(second.step_count, reference.step_count);
  ASSERT_EQ(second.p.size(), reference.p.size());
  EXPECT_EQ(std::memcmp(second.p.x.data(), reference.p.x.data(), sizeof(Vec3) * second.p.size()), 0)
      << "positions differ";
  expect_same_world(second, reference);

  // The comparison can fail: one ulp of one velocity changes the end state.
  // (The fastest particle's largest component: an ulp of a component near
  // zero could be rounded away before it reaches a position.)
  const World nudged = restarted([](World& w) {
    std::size_t fast = 0;
    for (std::size_t i = 0; i < w.p.size(); ++i)
      if (w.p.v[i].norm() > w.p.v[fast].norm()) fast = i;
    int c = 0;
    w.p.v[fast].cwiseAbs().maxCoeff(&c);
    w.p.v[fast][c] = std::nextafter(w.p.v[fast][c], INFINITY);
  });
  EXPECT_NE(nudged.state_hash(), reference.state_hash());
  // ...and so does dropping the stored forces, which the first half-kick uses.
  const World no_forces = restarted([](World& w) {
    for (auto& f : w.p.f) f.setZero();
  });
  EXPECT_NE(no_forces.state_hash(), reference.state_hash());
}

TEST_F(Checkpoint, RoundTripRestoresEveryArrayExactly) {
  World saved = settled_box_world();
  saved.run_steps(500);
  for (int k = 0; k < 5; ++k) saved.rng.next();  // a state no reseed gives
  saved.p.set_mobility(3, Mobility::fixed);
  saved.walls[2].active = false;
  saved.walls[1].half_u = 0.5;  // a finite plane among infinite ones
  // What stages may change during a run, so that it differs from the setup.
  saved.servos[0].target_force = 0.35;
  saved.servos[0].fixed_velocity = Vec3(0, -1e-3, 0);
  saved.gravity = Vec3(0.1, 0, -9.81);
  saved.dt *= 0.75;
  saved.local_damping = 0.15;
  saved.reorder_on_build = false;
  saved.nl.skin = 2.5e-4;
  const RunState rs_saved = some_run_state();
  const std::string path = file("round_trip.h5");
  save_checkpoint(path, saved, rs_saved, kScenarioHash);

  World loaded = box_world();
  RunState rs;
  load_checkpoint(path, loaded, rs, kScenarioHash);
  expect_same_world(loaded, saved);
  expect_same_run_state(rs, rs_saved);
  EXPECT_EQ(loaded.contact_count(), saved.contact_count());
  EXPECT_EQ(loaded.rng.next(), saved.rng.next());
  EXPECT_EQ(loaded.state_hash(), saved.state_hash());
}

TEST_F(Checkpoint, RoundTripOfEmptyArrays) {
  // No particles, no servos, a plane and a cylinder with empty candidate lists.
  auto empty_world = [] {
    World w = world_with(soil(), Vec3(0, 0, -9.81), 1e-6);
    Wall mould;
    mould.name = "mould";
    mould.shape = WallShape::cylinder;
    mould.radius = 0.05;
    mould.length = 0.1;
    w.walls = {floor_plane(), mould};
    w.prepare();
    return w;
  };
  World saved = empty_world();
  saved.run_steps(3);
  saved.walls[1].velocity = Vec3(0, 0, -0.01);
  const std::string path = file("empty.h5");
  save_checkpoint(path, saved, RunState{}, kScenarioHash);

  World loaded = empty_world();
  loaded.p.add(0, Vec3::Zero(), 1e-3, 2650, 0);  // must be replaced by "no particles"
  RunState rs = some_run_state();
  load_checkpoint(path, loaded, rs, kScenarioHash);
  EXPECT_EQ(loaded.p.size(), 0u);
  EXPECT_EQ(loaded.nl.size(), 0u);
  expect_same_world(loaded, saved);
  expect_same_run_state(rs, RunState{});

  // A world with particles but no walls at all.
  World bare = world_with(soil(), Vec3::Zero(), 1e-6);
  bare.p.add(4, Vec3(0, 0, 0), 1e-3, 2650, 0);
  bare.p.add(9, Vec3(1.9e-3, 0, 0), 1e-3, 2650, 0);
  bare.prepare();
  bare.run_steps(2);
  save_checkpoint(path, bare, RunState{}, kScenarioHash);
  World bare_loaded = world_with(soil(), Vec3::Zero(), 1e-6);
  bare_loaded.prepare();
  load_checkpoint(path, bare_loaded, rs, kScenarioHash);
  expect_same_world(bare_loaded, bare);
}

TEST_F(Checkpoint, RefusesACheckpointOfAnotherScenario) {
  const std::string path = save_settled(file("other.h5"));
  World w = box_world();
  const std::uint64_t before = w.state_hash();
  const std::string msg = load_error(path, w, 0x0123456789abcdefull);
  EXPECT_TRUE(contains(msg, "different scenario")) << msg;
  EXPECT_TRUE(contains(msg, path)) << msg;
  EXPECT_TRUE(contains(msg, "0x5eed5eed12345678")) << msg;
  EXPECT_TRUE(contains(msg, "0x0123456789abcdef")) << msg;
  EXPECT_EQ(w.state_hash(), before) << "a refused checkpoint changed the world";
  EXPECT_EQ(load_error(path, w), "");  // the right scenario loads it
}

TEST_F(Checkpoint, RefusesTruncatedTextAndMissingFiles) {
  const std::string good = save_settled(file("good.h5"));
  World w = box_world();
  const std::uint64_t before = w.state_hash();

  const std::string bytes = read_bytes(good);
  ASSERT_GT(bytes.size(), 1000u);
  const std::string truncated = file("truncated.h5");
  write_bytes(truncated, bytes.substr(0, bytes.size() / 2));
  std::string msg = load_error(truncated, w);
  EXPECT_FALSE(msg.empty()) << "a truncated file was accepted";
  EXPECT_TRUE(contains(msg, truncated)) << msg;
  EXPECT_TRUE(contains(msg, "truncated")) << msg;

  const std::string text = file("notes.txt");
  write_bytes(text, "stage = 1\nthis is not a checkpoint\n");
  msg = load_error(text, w);
  EXPECT_TRUE(contains(msg, text)) << msg;
  EXPECT_TRUE(contains(msg, "not an HDF5 file")) << msg;

  const std::string missing = file("missing.h5");
  msg = load_error(missing, w);
  EXPECT_TRUE(contains(msg, missing)) << msg;
  EXPECT_TRUE(contains(msg, "does not exist")) << msg;

  EXPECT_EQ(w.state_hash(), before) << "a refused checkpoint changed the world";
}

TEST_F(Checkpoint, RefusesDifferentWalls) {
  const std::string path = save_settled(file("walls.h5"));
  World fewer = box_world();
  fewer.walls.pop_back();
  fewer.servos.clear();
  std::string msg = load_error(path, fewer);
  EXPECT_TRUE(contains(msg, path) && contains(msg, "6 walls")) << msg;

  World renamed = box_world();
  renamed.walls[5].name = "tool";
  msg = load_error(path, renamed);
  EXPECT_TRUE(contains(msg, path) && contains(msg, "'lid'") && contains(msg, "'tool'")) << msg;
}

// These two forge files with HDF5 directly (an independent writer): no file
// that save_checkpoint writes has them.
TEST_F(Checkpoint, RefusesANewerFormatVersion) {
  const std::string path = save_settled(file("newer.h5"));
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
    const std::int32_t newer = kCheckpointFormatVersion + 1;
    ASSERT_GE(H5Awrite(a, H5T_NATIVE_INT32, &newer), 0);
    H5Aclose(a);
    H5Fclose(f);
  }
  World w = box_world();
  const std::string msg = load_error(path, w);
  EXPECT_TRUE(contains(msg, path) && contains(msg, "newer")) << msg;
}

TEST_F(Checkpoint, NamesAMissingDataset) {
  const std::string path = save_settled(file("incomplete.h5"));
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Ldelete(f, "/neighbours/delta0", H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  World w = box_world();
  const std::uint64_t before = w.state_hash();
  const std::string msg = load_error(path, w);
  EXPECT_TRUE(contains(msg, path) && contains(msg, "/neighbours/delta0") &&
              contains(msg, "missing"))
      << msg;
  EXPECT_EQ(w.state_hash(), before) << "a refused checkpoint changed the world";
}

TEST_F(Checkpoint, SavesAtomically) {
  const World w = settled_box_world();
  const std::string path = file("run.h5");
  save_checkpoint(path, w, RunState{}, 1);
  save_checkpoint(path, w, some_run_state(), kScenarioHash);  // over the old one
  for (const auto& e : fs::directory_iterator(fs::path(path).parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left behind: " << e.path();
  World loaded = box_world();
  EXPECT_EQ(load_error(path, loaded), "") << "the second save did not replace the first";
  const std::string good_bytes = read_bytes(path);

  // The temporary cannot be created (its name is taken by a directory): the
  // save fails and the last good checkpoint is untouched. The names count up
  // ("..._<n>"): the save's is the one after this probe's.
  const std::string probe = unique_temporary_suffix();
  const std::size_t cut = probe.rfind('_');
  const std::string tmp =
      path + probe.substr(0, cut + 1) + std::to_string(std::stoul(probe.substr(cut + 1)) + 1);
  fs::create_directory(tmp);
  EXPECT_THROW(save_checkpoint(path, w, RunState{}, 99), Error);
  EXPECT_TRUE(fs::is_directory(tmp)) << "removed a .tmp the save did not create";
  fs::remove(tmp);
  EXPECT_EQ(read_bytes(path), good_bytes);
  World again = box_world();
  EXPECT_EQ(load_error(path, again), "");

  // The target is a directory: the rename fails, the directory stays and no
  // temporary is left behind.
  const std::string as_dir = file("a_directory");
  fs::create_directory(as_dir);
  write_bytes(fs::path(as_dir) / "keep.txt", "keep");
  try {
    save_checkpoint(as_dir, w, RunState{}, kScenarioHash);
    ADD_FAILURE() << "saving over a directory did not throw";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), as_dir)) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(as_dir));
  EXPECT_EQ(read_bytes(fs::path(as_dir) / "keep.txt"), "keep");
  for (const auto& e : fs::directory_iterator(fs::path(as_dir).parent_path()))
    EXPECT_EQ(e.path().filename().string().find("a_directory.tmp"), std::string::npos)
        << "left behind: " << e.path();

  // The directory cannot be written (it is a regular file, so nothing can be
  // created under it, even by root): Error, and the file is unchanged.
  const std::string regular = file("regular");
  write_bytes(regular, "old contents");
  const std::string under = regular + "/run.h5";
  try {
    save_checkpoint(under, w, RunState{}, kScenarioHash);
    ADD_FAILURE() << "saving under a regular file did not throw";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), under)) << e.what();
  }
  EXPECT_EQ(read_bytes(regular), "old contents");
}
