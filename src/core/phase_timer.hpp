// Wall-clock time spent in each phase of the step, for the benchmark's
// per-phase breakdown and the run summary.
#pragma once
#include <array>
#include <chrono>

namespace terron {

enum class Phase {
  motion,
  integrate,
  neighbours,
  pair_forces,
  wall_forces,
  scatter,
  output,
  count
};
inline const char* phase_name(Phase p) {
  static const char* names[] = {"motion+servo", "integrate", "neighbours", "pair forces",
                                "wall forces",  "scatter",   "output"};
  return names[int(p)];
}

class PhaseTimer {
 public:
  using clock = std::chrono::steady_clock;
  std::array<double, int(Phase::count)> seconds{};
  void start() { t0 = clock::now(); }
  void stop(Phase p) {
    const auto t1 = clock::now();
    seconds[int(p)] += std::chrono::duration<double>(t1 - t0).count();
    t0 = t1;
  }
  double total() const {
    double s = 0;
    for (double x : seconds) s += x;
    return s;
  }

 private:
  clock::time_point t0 = clock::now();
};

}  // namespace terron
