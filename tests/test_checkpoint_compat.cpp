// Checkpoint reading beyond the round trip (test_checkpoint.cpp): files of older layouts
// still load, and files whose values are wrong are refused by name and leave the world as
// it was. The field lists serve writing and reading alike, so these paths are where a
// reader could drift from what it used to accept.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "world_fixtures.hpp"

namespace fs = std::filesystem;
using namespace terron;
using namespace terron::testing;

namespace {

constexpr std::uint64_t kHash = 0x1234abcd5678ef00ull;

// A few grains on a floor under a servo-driven lid with an integral term, some steps in.
World small_world() {
  World w = world_with(soil(30, 0.2), Vec3(0, 0, -9.81), 1e-6);
  for (std::uint32_t k = 0; k < 8; ++k)
    w.p.add(k, Vec3(1.5e-3 + 2.6e-3 * (k % 4), 1.5e-3, 1.3e-3 + 2.6e-3 * (k / 4)), 1.2e-3, 2650.0,
            0);
  add_floor_and_servo_lid(w, 8e-3, 0.1);
  w.servos[0].integral_gain = 0.01;
  w.prepare();
  w.run_steps(200);
  return w;
}

// Runs `edit` on the open file (read-write).
void edit_file(const std::string& path, const std::function<void(hid_t)>& edit) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  edit(f);
  H5Fclose(f);
}

// Replaces dataset `name` by a 1-D array (or a scalar when scalar is true) of `values`.
template <class T>
void replace(hid_t f, const char* name, hid_t type, const std::vector<T>& values,
             bool scalar = false) {
  ASSERT_GE(H5Ldelete(f, name, H5P_DEFAULT), 0) << name;
  const hsize_t n = values.size();
  const hid_t space = scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr);
  const hid_t d = H5Dcreate2(f, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(d);
  H5Sclose(space);
}

class CheckpointCompat : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("terron_checkpoint_compat_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "ck.h5").string();
    saved_ = small_world();
    save_checkpoint(path_, saved_, RunState{}, kHash);
  }
  void TearDown() override {
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // The refusal's message ("" if none); a refused load must leave the world untouched.
  std::string refusal() {
    World w = small_world();
    w.run_steps(10);
    const double time = w.time;
    const std::size_t n = w.p.size();
    RunState rs;
    rs.stage = 3;
    try {
      load_checkpoint(path_, w, rs, kHash);
    } catch (const Error& e) {
      EXPECT_EQ(w.time, time);
      EXPECT_EQ(w.p.size(), n);
      EXPECT_EQ(rs.stage, 3);
      return e.what();
    }
    return "";
  }

  fs::path dir_;
  std::string path_;
  World saved_;
};

TEST_F(CheckpointCompat, AFileFromBeforeTheServoIntegralTermLoadsAsProportionalServos) {
  edit_file(path_, [](hid_t f) {
    for (const char* name :
         {"/servos/integral_gain", "/servos/error_sum", "/servos/stiffness_smoothed"})
      ASSERT_GE(H5Ldelete(f, name, H5P_DEFAULT), 0) << name;
  });
  World w = small_world();
  RunState rs;
  load_checkpoint(path_, w, rs, kHash);
  ASSERT_EQ(w.servos.size(), 1u);
  EXPECT_EQ(w.servos[0].integral_gain, 0.0);
  EXPECT_EQ(w.servos[0].error_sum, 0.0);
  EXPECT_EQ(w.servos[0].stiffness_smoothed, 0.0);
  EXPECT_EQ(w.servos[0].wall, saved_.servos[0].wall);
  EXPECT_EQ(w.servos[0].target_force, saved_.servos[0].target_force);
  EXPECT_EQ(w.time, saved_.time);
}

TEST_F(CheckpointCompat, AFileFromBeforeTheServoKnewTheDashpotLoadsWithSpringsAlone) {
  edit_file(path_, [](hid_t f) {
    for (const char* name : {"/walls/0/contact_damping", "/walls/1/contact_damping"})
      ASSERT_GE(H5Ldelete(f, name, H5P_DEFAULT), 0) << name;
  });
  World w = small_world();
  RunState rs;
  load_checkpoint(path_, w, rs, kHash);
  EXPECT_EQ(w.walls[1].contact_damping, 0.0);
  EXPECT_EQ(w.walls[1].contact_stiffness, saved_.walls[1].contact_stiffness);
  EXPECT_EQ(w.servos[0].stiffness_smoothed, saved_.servos[0].stiffness_smoothed);
  EXPECT_EQ(w.time, saved_.time);
}

TEST_F(CheckpointCompat, FormatVersion1WithoutToolsLoadsForAScenarioWithoutTools) {
  edit_file(path_, [](hid_t f) {
    ASSERT_GE(H5Ldelete(f, "/tools", H5P_DEFAULT), 0);
    const std::int32_t one = 1;
    const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT32, &one);
    H5Aclose(a);
  });
  World w = small_world();
  RunState rs;
  load_checkpoint(path_, w, rs, kHash);
  EXPECT_EQ(w.time, saved_.time);
  EXPECT_EQ(w.step_count, saved_.step_count);
}

TEST_F(CheckpointCompat, AnInvalidWallShapeIsRefused) {
  edit_file(path_, [](hid_t f) {
    replace<std::int32_t>(f, "/walls/1/shape", H5T_NATIVE_INT32, {7}, true);
  });
  const std::string msg = refusal();
  EXPECT_NE(msg.find("wall 'lid' has an invalid shape"), std::string::npos) << msg;
}

TEST_F(CheckpointCompat, AnInvalidMobilityIsRefused) {
  edit_file(path_, [](hid_t f) {
    replace<std::uint8_t>(f, "/particles/mobility", H5T_NATIVE_UINT8,
                          std::vector<std::uint8_t>(8, 9));
  });
  const std::string msg = refusal();
  EXPECT_NE(msg.find("invalid mobility of particle"), std::string::npos) << msg;
}

TEST_F(CheckpointCompat, ARandomStateOfTheWrongLengthIsRefused) {
  edit_file(path_, [](hid_t f) {
    replace<std::uint64_t>(f, "/world/rng_state", H5T_NATIVE_UINT64, {1, 2, 3});
  });
  const std::string msg = refusal();
  EXPECT_NE(msg.find("dataset /world/rng_state must hold 4 values"), std::string::npos) << msg;
}

TEST_F(CheckpointCompat, ServoColumnsOfDifferentLengthsAreRefused) {
  edit_file(path_, [](hid_t f) {
    replace<double>(f, "/servos/gain", H5T_NATIVE_DOUBLE, {0.1, 0.2});
  });
  const std::string msg = refusal();
  EXPECT_NE(msg.find("servo arrays have different lengths"), std::string::npos) << msg;
}

TEST_F(CheckpointCompat, AServoOfAMissingWallIsRefused) {
  edit_file(path_,
            [](hid_t f) { replace<std::int32_t>(f, "/servos/wall", H5T_NATIVE_INT32, {5}); });
  const std::string msg = refusal();
  EXPECT_NE(msg.find("servo 0 drives a wall that does not exist"), std::string::npos) << msg;
}

TEST_F(CheckpointCompat, ARenamedWallIsRefusedNamingBoth) {
  const std::string msg = [&] {
    World w = small_world();
    w.walls[1].name = "top";
    RunState rs;
    try {
      load_checkpoint(path_, w, rs, kHash);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(msg.find("wall 1 is named 'lid' in the checkpoint but 'top' in the scenario"),
            std::string::npos)
      << msg;
}

}  // namespace
