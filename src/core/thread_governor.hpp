// Keeps a run's OpenMP thread count at the cores other processes leave idle,
// while it runs. A run that chose 2 threads on an idle 2-core machine and is
// then joined by a CPU-bound neighbour waits, at every barrier of every step,
// for a thread the scheduler has parked behind the neighbour (measured 0.6x
// of one thread with the bounded spin, 0.1x with libgomp's long spin:
// BENCHMARKS.md "Threads on a shared machine"). Results are bitwise the same
// for any thread count, so the count may change between any two steps.
//
// Within what the load allows, the count is also measured on the run
// (core/thread_probe.hpp): one thread where it steps faster than the allowed
// count, as it does for some scenes of a few thousand grains.
//
// Enabled only for a run whose user named no thread count, and only on the
// thread that enabled it (a calibration's case threads set their own counts).
#pragma once
#include <chrono>
#include <cstdint>
#include <memory>

#include "core/thread_probe.hpp"

namespace terron {

class ThreadGovernor {
 public:
  // max_threads: the most threads to use (the machine's cores); report: say on stderr when
  // the count changes. Starts from the calling thread's current count (omp_get_max_threads).
  ThreadGovernor(int max_threads, bool report);
  // Called once per step; reads the clock every few steps for the probe, and samples the
  // machine's load about twice a second.
  void tick() {
    if (++steps_ < kStepsBetweenClockReads) return;
    steps_ = 0;
    on_clock_read();
  }
  int threads() const { return threads_; }
  // The thread count for `others_busy` cores held by other processes out of `cores`
  // (at least 1, at most max): the cores left, rounded.
  static int threads_for(double others_busy, int cores, int max_threads);

 private:
  // A clock read costs tens of nanoseconds, a step at least microseconds.
  static constexpr int kStepsBetweenClockReads = 16;
  void on_clock_read();
  void sample_load_if_due(std::chrono::steady_clock::time_point now);
  void report_probe_choice();
  int max_threads_, threads_, allowed_, pending_ = 0, pending_count_ = 0;
  bool report_;
  int steps_ = 0;
  ThreadProbe probe_;
  int reported_choice_ = 0;
  std::chrono::steady_clock::time_point last_, last_read_;
  long long total0_ = 0, idle0_ = 0, own0_ = 0;
  bool have_sample_ = false;
};

// The calling thread's governor (null: none); World::step ticks it.
ThreadGovernor* thread_governor();
void set_thread_governor(std::unique_ptr<ThreadGovernor> g);
inline void thread_governor_tick() {
  if (ThreadGovernor* g = thread_governor()) g->tick();
}

// Jiffies of all cores (total, idle + iowait) from /proc/stat and of this process (user +
// system) from /proc/self/stat; false where /proc cannot be read.
bool read_machine_cpu(long long& total, long long& idle);
bool read_own_cpu(long long& own);

}  // namespace terron
