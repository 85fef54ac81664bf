// `terron run` killed with SIGKILL at several points, then the same command
// again (with --restart from the periodic checkpoint it left, or from nothing
// when none was written yet), ends with the same bits as a run never
// interrupted: the final state, every history row and every VTK file. This is
// what makes a long run safe to interrupt: the checkpoint, the history rows up
// to it and the VTK series are all that a resumed run needs, and none of them
// may be half-written when the kill lands.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "scenario_text.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

// A run of ~17,000 steps (1-2 s) with a checkpoint every 0.003 s of simulated time, a history
// row every 0.5 ms and a VTK frame every 1 ms, so a kill can land between any two of them.
std::string long_scenario() {
  std::string s = terron::testing::small_scenario(1500);
  auto set = [&](const std::string& from, const std::string& to) {
    const auto p = s.find(from);
    if (p == std::string::npos) throw std::runtime_error("scenario text lacks " + from);
    s.replace(p, from.size(), to);
  };
  set("duration = 0.004", "duration = 0.02");
  set("checkpoint_interval = 0.002", "checkpoint_interval = 0.003");
  set("vtk_interval = 0.002", "vtk_interval = 0.001");
  return s;
}

int run_to_end(const std::string& args) {
  const std::string cmd = std::string(TERRON_BINARY) + " " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Starts terron, waits until `ready` says so (or the delay after it has passed), kills it with
// SIGKILL and returns true if it was still running then.
bool run_and_kill(const std::vector<std::string>& args, const std::function<bool()>& ready,
                  std::chrono::milliseconds delay_after_ready) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(TERRON_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    freopen("/dev/null", "w", stderr);
    execv(TERRON_BINARY, argv.data());
    _exit(127);
  }
  const auto give_up = std::chrono::steady_clock::now() + 60s;
  while (!ready() && std::chrono::steady_clock::now() < give_up) std::this_thread::sleep_for(1ms);
  std::this_thread::sleep_for(delay_after_ready);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

std::map<std::string, std::string> files_below(const fs::path& d) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(d)) {
    if (!e.is_regular_file() || e.path().filename() == "summary.json") continue;
    std::ifstream in(e.path(), std::ios::binary);
    files[fs::relative(e.path(), d).string()].assign((std::istreambuf_iterator<char>(in)), {});
  }
  return files;
}

nlohmann::json summary(const fs::path& d) {
  std::ifstream in(d / "summary.json");
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(KillRestartRun, SameBitsAsAnUninterruptedRun) {
  const fs::path d = fs::temp_directory_path() / "terron_kill_restart_run";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string scenario = (d / "s.toml").string();
  std::ofstream(scenario) << long_scenario();
  ASSERT_EQ(run_to_end("run -q " + scenario + " -o " + (d / "whole").string()), 0);
  const auto whole = files_below(d / "whole");
  ASSERT_GT(whole.size(), 40u);  // history, final.h5, the .pvd and many frames

  struct KillPoint {
    std::string name;
    bool wait_for_checkpoint;
    std::chrono::milliseconds delay;
  };
  // Before any checkpoint (the rerun starts from nothing), just after the first one, and
  // after several more with frames and history rows written past the last one.
  for (const KillPoint& k : {KillPoint{"before_checkpoint", false, 0ms},
                             KillPoint{"at_first_checkpoint", true, 0ms},
                             KillPoint{"later", true, 400ms}}) {
    const fs::path out = d / k.name, work = d / (k.name + ".incomplete");
    const fs::path checkpoint = work / "checkpoint.h5";
    auto ready = [&] {
      return k.wait_for_checkpoint ? fs::exists(checkpoint) : fs::exists(work / "history.csv");
    };
    ASSERT_TRUE(run_and_kill({"run", "-q", scenario, "-o", out.string()}, ready, k.delay))
        << k.name << ": the run ended before the kill; the scenario is too short for this machine";
    ASSERT_FALSE(fs::exists(out)) << k.name << ": a killed run never looks finished";
    const bool resumable = fs::exists(checkpoint);
    EXPECT_EQ(resumable, k.wait_for_checkpoint) << k.name;
    const std::string again = "run -q " + scenario + " -o " + out.string() +
                              (resumable ? " --restart " + checkpoint.string() : "");
    ASSERT_EQ(run_to_end(again), 0) << k.name;
    EXPECT_EQ(summary(out)["state_hash"], summary(d / "whole")["state_hash"]) << k.name;
    const auto resumed = files_below(out);
    EXPECT_EQ(resumed.size(), whole.size()) << k.name;
    for (const auto& [name, bytes] : resumed)
      EXPECT_TRUE(whole.count(name)) << k.name << ": " << name << " is not in the whole run's";
    for (const auto& [name, bytes] : whole) {
      auto it = resumed.find(name);
      ASSERT_NE(it, resumed.end()) << k.name << ": " << name << " missing";
      EXPECT_TRUE(it->second == bytes) << k.name << ": " << name << " differs";
    }
    if (resumable) {
      const auto r = summary(out)["restart"];
      EXPECT_EQ(r["checkpoint"], checkpoint.string()) << k.name;
      EXPECT_GT(r["step"].get<long long>(), 0) << k.name;
      EXPECT_GT(r["history_rows_continued"].get<long long>(), 0) << k.name;
      EXPECT_GT(r["vtk_frames_continued"].get<long long>(), 0) << k.name;
    } else {
      EXPECT_FALSE(summary(out).contains("restart")) << k.name;
    }
  }
  fs::remove_all(d);
}
