// --force replaces only what terron itself published: never the working
// folder, a folder or file the user made, a cache folder, or anything outside
// the output root. Each case runs the real command in a scratch working folder
// and checks both the refusal and that every file that was there survives.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "scenario_text.hpp"
#include "run/output_folders.hpp"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("terron_safety_" + name);
  fs::remove_all(d);
  fs::create_directories(d / "work");
  return d / "work";
}

struct Outcome {
  int code = -1;
  std::string err;
};

// Runs terron in `cwd` with `args`; stderr is captured.
Outcome terron_in(const fs::path& cwd, const std::string& args) {
  const fs::path err = cwd.parent_path() / "stderr.txt";
  const std::string cmd = "cd '" + cwd.string() + "' && " + TERRON_BINARY + " " + args +
                          " > /dev/null 2> '" + err.string() + "'";
  const int rc = std::system(cmd.c_str());
  Outcome o;
  o.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(err);
  o.err.assign((std::istreambuf_iterator<char>(in)), {});
  return o;
}

std::string scenario_named(const std::string& name) {
  const std::string s = terron::testing::small_scenario(60);
  return std::regex_replace(s, std::regex("name = \"small\""), "name = \"" + name + "\"",
                            std::regex_constants::format_first_only);
}

// Every regular file below `d`, with its contents: what must survive a refused run.
std::map<std::string, std::string> snapshot(const fs::path& d) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(d)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    files[fs::relative(e.path(), d).string()].assign((std::istreambuf_iterator<char>(in)), {});
  }
  return files;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

}  // namespace

TEST(OutputSafety, PlainFileNames) {
  for (const char* ok : {"settle_mould", "a", "run-2.b+c", "tillage_blade45"})
    EXPECT_TRUE(terron::is_plain_file_name(ok)) << ok;
  for (const char* bad : {"", ".", "..", "../../x", "a/b", ".hidden", "-rf", "a b", "x\ty"})
    EXPECT_FALSE(terron::is_plain_file_name(bad)) << bad;
  EXPECT_FALSE(terron::is_plain_file_name(std::string(129, 'a')));
}

// A name that is not a plain file name would put out/<name> at out/, the working folder or
// outside out/: refused before anything is touched, with or without --force.
TEST(OutputSafety, NamesThatAreNotPlainFileNamesAreRefused) {
  for (const std::string name : {"..", "", ".", "../../x", "a/b"}) {
    const fs::path cwd = scratch("name");
    write(cwd / "s.toml", scenario_named(name));
    write(cwd / "out" / "specimens" / "specimen-1.json", "{}");
    write(cwd / "keep.txt", "user data");
    const auto before = snapshot(cwd.parent_path());
    const Outcome o = terron_in(cwd, "run -q s.toml --force");
    EXPECT_EQ(o.code, 2) << name << ": " << o.err;
    EXPECT_NE(o.err.find("name"), std::string::npos) << name << ": " << o.err;
    auto after = snapshot(cwd.parent_path());
    after.erase("stderr.txt");
    auto expected = before;
    expected.erase("stderr.txt");
    EXPECT_EQ(after, expected) << name;
    EXPECT_FALSE(fs::exists(cwd.parent_path() / "x")) << name;  // out/../../x
  }
}

// -o naming the working folder or one above it would replace the folder the user works in.
TEST(OutputSafety, OutputFolderContainingTheWorkingFolderIsRefused) {
  for (const std::string dir : {".", "..", "./", "sub/..", "/"}) {
    const fs::path cwd = scratch("cwd");
    write(cwd / "s.toml", scenario_named("small"));
    write(cwd / "keep.txt", "user data");
    const auto before = snapshot(cwd);
    const Outcome o = terron_in(cwd, "run -q s.toml --force -o " + dir);
    EXPECT_EQ(o.code, 2) << dir << ": " << o.err;
    EXPECT_NE(o.err.find("output folder"), std::string::npos) << dir << ": " << o.err;
    EXPECT_EQ(snapshot(cwd), before) << dir;
  }
}

// A folder terron did not publish (no marker), a cache folder, and a file are never replaced.
TEST(OutputSafety, ForceNeverReplacesWhatTerronDidNotPublish) {
  const fs::path cwd = scratch("foreign");
  write(cwd / "s.toml", scenario_named("small"));
  write(cwd / "mine" / "thesis.tex", "years of work");
  write(cwd / "out" / "specimens" / "specimen-1.json", "{}");
  write(cwd / "plain_file", "not a folder");
  const auto before = snapshot(cwd);
  struct Case {
    std::string args, expect;
  };
  for (const Case& c : {Case{"-o mine", "was not made by terron"},
                        Case{"-o out/specimens", "was not made by terron"},
                        Case{"-o plain_file", "not a folder"},
                        Case{"-o mine/thesis.tex", "not a folder"}}) {
    const Outcome o = terron_in(cwd, "run -q s.toml --force " + c.args);
    EXPECT_EQ(o.code, 2) << c.args << ": " << o.err;
    EXPECT_NE(o.err.find(c.expect), std::string::npos) << c.args << ": " << o.err;
    EXPECT_EQ(snapshot(cwd), before) << c.args;
  }
  // A leftover work folder that terron did not make is not deleted either.
  write(cwd / "res.incomplete" / "notes.txt", "mine");
  const Outcome o = terron_in(cwd, "run -q s.toml -o res");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find("res.incomplete"), std::string::npos) << o.err;
  EXPECT_TRUE(fs::exists(cwd / "res.incomplete" / "notes.txt"));
  EXPECT_FALSE(fs::exists(cwd / "res"));
}

// What terron published carries the marker, and --force replaces it (and only then).
TEST(OutputSafety, ForceReplacesAnEarlierTerronResult) {
  const fs::path cwd = scratch("replace");
  write(cwd / "s.toml", scenario_named("small"));
  ASSERT_EQ(terron_in(cwd, "run -q s.toml").code, 0);
  const fs::path out = cwd / "out" / "small";
  ASSERT_TRUE(fs::exists(out / terron::kOutputMarker));
  write(out / "stale.txt", "from before");
  const Outcome refused = terron_in(cwd, "run -q s.toml");
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("--force"), std::string::npos) << refused.err;
  EXPECT_TRUE(fs::exists(out / "stale.txt"));
  const Outcome forced = terron_in(cwd, "run -q s.toml --force");
  ASSERT_EQ(forced.code, 0) << forced.err;
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(cwd / "out" / "small.replaced"));
  EXPECT_FALSE(fs::exists(cwd / "out" / "small.incomplete"));
}
