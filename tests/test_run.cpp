// src/run: the output folder rules (run/output_folders.hpp) called directly,
// in a scratch folder: what a run may create, replace or must refuse.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "core/error.hpp"
#include "run/output_folders.hpp"
#include "run/runner.hpp"

namespace fs = std::filesystem;
using terron::check_output_folders;
using terron::Error;
using terron::OutputFolders;

namespace {

class OutputFolderRules : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("terron_test_run_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static void touch(const fs::path& p, const std::string& text = "x") {
    std::ofstream(p) << text;
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  fs::path dir_;
};

TEST(PlainFileName, AcceptsOneSafePathComponentOnly) {
  for (const char* ok : {"run1", "bed_50k", "a.b", "x-y+z", "A"})
    EXPECT_TRUE(terron::is_plain_file_name(ok)) << ok;
  for (const char* bad : {"", ".", "..", ".hidden", "-o", "a/b", "a\\b", "a b", "caf\xc3\xa9"})
    EXPECT_FALSE(terron::is_plain_file_name(bad)) << bad;
  EXPECT_TRUE(terron::is_plain_file_name(std::string(128, 'a')));
  EXPECT_FALSE(terron::is_plain_file_name(std::string(129, 'a')));
}

TEST_F(OutputFolderRules, DefaultIsOutSlashNameWithAnIncompleteWorkFolder) {
  const std::string name = "terron_test_run_default_" + std::to_string(::getpid());
  const OutputFolders f = check_output_folders("", false, name);
  EXPECT_EQ(f.final_dir, (fs::path("out") / name).string());
  EXPECT_EQ(f.work_dir, f.final_dir + ".incomplete");
  EXPECT_FALSE(f.force);
  // A trailing separator names the same folder.
  const OutputFolders g = check_output_folders((dir_ / "res/").string(), false, "bed");
  EXPECT_EQ(g.final_dir, (dir_ / "res").string());
}

TEST_F(OutputFolderRules, NameThatIsNotAPlainFileNameIsRefused) {
  EXPECT_THROW(check_output_folders("", false, "../escape"), Error);
  EXPECT_THROW(check_output_folders("", false, "a/b"), Error);
  // With -o the name does not name a folder.
  EXPECT_NO_THROW(check_output_folders((dir_ / "res").string(), false, "a/b"));
}

TEST_F(OutputFolderRules, WorkingFolderAndItsParentsAreRefusedEvenWithForce) {
  const fs::path cwd = fs::current_path();
  EXPECT_THROW(check_output_folders(cwd.string(), true, "x"), Error);
  EXPECT_THROW(check_output_folders(cwd.parent_path().string(), true, "x"), Error);
  EXPECT_THROW(check_output_folders(".", true, "x"), Error);
}

TEST_F(OutputFolderRules, ExistingResultNeedsForceAndTerronsMarker) {
  const fs::path out = dir_ / "res";
  fs::create_directories(out);
  EXPECT_THROW(check_output_folders(out.string(), false, "x"), Error) << "exists, no --force";
  EXPECT_THROW(check_output_folders(out.string(), true, "x"), Error) << "the user's folder";
  touch(out / terron::kOutputMarker);
  EXPECT_THROW(check_output_folders(out.string(), false, "x"), Error) << "marked, no --force";
  const OutputFolders f = check_output_folders(out.string(), true, "x");
  EXPECT_TRUE(f.force);
  // A file is never replaced.
  touch(dir_ / "file");
  EXPECT_THROW(check_output_folders((dir_ / "file").string(), true, "x"), Error);
}

TEST_F(OutputFolderRules, UnmarkedLeftoverWorkFolderIsRefusedAnEmptyOneIsNot) {
  const fs::path out = dir_ / "res";
  fs::create_directories(dir_ / "res.incomplete");
  EXPECT_NO_THROW(check_output_folders(out.string(), false, "x")) << "an empty leftover";
  touch(dir_ / "res.incomplete" / "notes.txt");
  EXPECT_THROW(check_output_folders(out.string(), false, "x"), Error);
  touch(dir_ / "res.incomplete" / terron::kOutputMarker);
  EXPECT_NO_THROW(check_output_folders(out.string(), false, "x")) << "a marked leftover";
}

TEST_F(OutputFolderRules, PublishMovesTheWorkFolderAndReplacesOnlyWithForce) {
  const fs::path out = dir_ / "res";
  OutputFolders f = check_output_folders(out.string(), false, "x");
  terron::prepare_work_folder(f);
  ASSERT_TRUE(fs::is_regular_file(fs::path(f.work_dir) / terron::kOutputMarker));
  EXPECT_FALSE(fs::exists(out)) << "nothing is published before the run finished";
  touch(fs::path(f.work_dir) / "result.txt", "first");
  // What a run killed mid-write leaves (checked_file's and the VTK series' temporaries) is not
  // published; a file that only looks alike is.
  fs::create_directories(fs::path(f.work_dir) / "vtk");
  touch(fs::path(f.work_dir) / "history.csv.tmpnode7-4242_3", "half");
  touch(fs::path(f.work_dir) / "vtk" / "run.pvd.tmp", "half");
  touch(fs::path(f.work_dir) / "notes.tmp.txt", "kept");
  terron::publish_output(f);
  EXPECT_FALSE(fs::exists(f.work_dir));
  EXPECT_EQ(slurp(out / "result.txt"), "first");
  EXPECT_FALSE(fs::exists(out / "history.csv.tmpnode7-4242_3"));
  EXPECT_FALSE(fs::exists(out / "vtk" / "run.pvd.tmp"));
  EXPECT_EQ(slurp(out / "notes.tmp.txt"), "kept");
  EXPECT_TRUE(fs::is_regular_file(out / terron::kOutputMarker));

  EXPECT_THROW(check_output_folders(out.string(), false, "x"), Error);
  f = check_output_folders(out.string(), true, "x");
  terron::prepare_work_folder(f);
  touch(fs::path(f.work_dir) / "result.txt", "second");
  terron::publish_output(f);
  EXPECT_EQ(slurp(out / "result.txt"), "second");
  EXPECT_FALSE(fs::exists(dir_ / "res.replaced")) << "the earlier result is deleted once replaced";
  EXPECT_FALSE(fs::exists(dir_ / "res.incomplete"));
}

// The library runs no programs: without a figure maker a run makes no figures.
TEST(RunOptions, NoFigureMakerByDefault) {
  const terron::RunOptions o;
  EXPECT_FALSE(o.make_figures);
}

}  // namespace
