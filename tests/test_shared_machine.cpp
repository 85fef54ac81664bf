// A run with the default thread setting beside a CPU-bound neighbour is never
// much slower than the same run on one thread. OpenMP threads that spin at
// barriers while another process holds their core wait a scheduler slice at
// every barrier: before the fix, 2 default threads beside one busy process ran
// a settling bed 10x slower than 1 thread (BENCHMARKS.md). This is a guard
// against that collapse coming back, not a speed measurement (the speeds are
// tools/bench/run_shared_machine.sh's): with the neighbour there first, the
// default must keep half the speed of one thread (measured 1.0x: it takes the
// idle core only); with a neighbour that starts once the run has chosen its
// threads, a third (measured 0.6x with the bounded spin; the collapse was 0.1x; the thread
// governor, core/thread_governor.hpp, needs about a second to follow a late neighbour, so on
// this short bed it changes little: its effect is measured by run_shared_machine.sh's longer
// late case, 0.95x of one thread against 0.71x before it).
// It runs alone (RUN_SERIAL).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "scenario_text.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

// 8,000 grains settling: large enough that every step runs its parallel phases on all threads.
std::string bed_scenario() {
  std::string s = terron::testing::small_scenario(8000);
  for (std::size_t p; (p = s.find("radius = 0.02")) != std::string::npos;)
    s.replace(p, 13, "radius = 0.04");
  return s;
}

// A process that keeps one core busy until killed.
pid_t start_neighbour() {
  const pid_t pid = fork();
  if (pid == 0) {
    volatile unsigned long x = 0;
    for (;;) x = x + 1;
  }
  return pid;
}

void stop(pid_t pid) {
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
}

// Wall seconds of one run; `threads` empty: the default (no OMP_NUM_THREADS, no wait policy).
// With `late_neighbour`, the neighbour starts once the run has chosen its threads.
double timed_run(const fs::path& dir, const std::string& threads, bool late_neighbour) {
  pid_t neighbour = late_neighbour ? -1 : start_neighbour();
  const std::string cmd = "env -u OMP_NUM_THREADS -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT " +
                          std::string(TERRON_BINARY) + " run -q " + (dir / "bed.toml").string() +
                          " --force -o " + (dir / "out").string() +
                          (threads.empty() ? "" : " --threads " + threads) + " > /dev/null 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  std::thread runner([&] { EXPECT_EQ(std::system(cmd.c_str()), 0); });
  if (late_neighbour) {
    std::this_thread::sleep_for(300ms);  // past the 100 ms load sample
    neighbour = start_neighbour();
  }
  runner.join();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stop(neighbour);
  return secs;
}

}  // namespace

TEST(SharedMachine, DefaultThreadsNeverCollapseBesideABusyProcess) {
  if (std::thread::hardware_concurrency() < 2)
    GTEST_SKIP() << "one core: there is no thread count to choose";
  const fs::path d = fs::temp_directory_path() / "terron_shared_machine";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "bed.toml") << bed_scenario();
  for (bool late : {false, true}) {
    // Best of two each, interleaved, so a passing disturbance hits both alike.
    double one = 1e9, dflt = 1e9;
    for (int rep = 0; rep < 2; ++rep) {
      one = std::min(one, timed_run(d, "1", late));
      dflt = std::min(dflt, timed_run(d, "", late));
    }
    EXPECT_LE(dflt, one / (late ? 0.33 : 0.5)) << (late ? "neighbour started during the run" : "neighbour first")
                               << ": default " << dflt << " s, 1 thread " << one << " s";
  }
  fs::remove_all(d);
}
