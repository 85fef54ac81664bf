// Independent tasks run side by side on threads of their own, each with its
// own OpenMP team, for work that splits into whole runs (the pressures of a
// direct shear test): such runs share no data and meet at no barrier, so
// they scale with the cores where one run's steps, waiting for each other
// twice a step, do not (BENCHMARKS.md, "The paper-sized direct shear in an hour").
#pragma once
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace terron {

// How many runs at once on `threads` threads, and the threads each run gets:
// as many runs as there are threads (at most `tasks`), the threads left over
// shared among them. One run at a time when there is one thread.
struct SideBySidePlan {
  int jobs = 1;
  int threads_per_job = 1;
};
inline SideBySidePlan side_by_side_plan(std::size_t tasks, int threads) {
  SideBySidePlan p;
  const std::size_t most = std::size_t(std::max(1, threads));
  p.jobs = int(std::clamp<std::size_t>(tasks, 1, most));
  p.threads_per_job = std::max(1, threads / p.jobs);
  return p;
}

// task(k) for k in [0, tasks), plan.jobs at a time in the order of k. With one
// job the tasks run on the caller's thread (its OpenMP team and thread
// governor unchanged). An exception of a task is rethrown here, the one of
// the lowest k first, after every started task has ended.
template <class Task>
void run_side_by_side(std::size_t tasks, const SideBySidePlan& plan, Task&& task) {
  if (plan.jobs <= 1) {
    for (std::size_t k = 0; k < tasks; ++k) task(k);
    return;
  }
  std::vector<std::exception_ptr> errors(tasks);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  auto worker = [&] {
    omp_set_num_threads(plan.threads_per_job);
    for (std::size_t k; !failed && (k = next++) < tasks;) {
      try {
        task(k);
      } catch (...) {
        errors[k] = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < plan.jobs; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace terron
