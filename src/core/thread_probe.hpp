// Chooses a run's thread count by measuring it on the run itself. The count
// the load allows is not always the fast one: on this project's 2-core
// machine the paper-sized compression (4,912 grains) steps 0.7x as fast on
// two threads as on one, the main tillage job 1.47x as fast (BENCHMARKS.md,
// "The thread count measured on the run"); which one a scene gets depends on
// its size, its serial parts and how the host shares its cores, so it is
// measured, not guessed. Results are the same bits for any thread count, so
// the count may change between any two steps.
//
// The probe times three windows, at the allowed count, at one thread and at
// the allowed count again (the mean of the two brackets a cost that drifts,
// as a settling bed's does); one thread is chosen when it steps more than
// `margin` faster. The choice holds for `hold_s`, then is measured again: a
// scene's cost changes as it runs (a bed settles, a tool enters the soil).
#pragma once
#include <cstdint>

namespace terron {

class ThreadProbe {
 public:
  struct Settings {
    double warmup_s = 0.5;  // first window after this much of the run (start-up costs)
    double window_s = 0.25;
    double hold_s = 20.0;
    double margin = 0.05;
  };
  ThreadProbe() = default;
  explicit ThreadProbe(Settings s) : s_(s) {}
  // `steps` run in the last `seconds` (at the count this returned last), and the count the
  // machine's load allows now; returns the count for the steps that follow.
  int update(std::int64_t steps, double seconds, int allowed);
  // The last measured rates, steps per second (0 before the first decision).
  double rate_allowed() const { return rate_many_; }
  double rate_one() const { return rate_one_; }
  // The count the last decision chose (0 before the first), and whether the count returned
  // now is a measuring window rather than that choice.
  int chosen() const { return chosen_; }
  bool measuring() const { return stage_ != Stage::hold && stage_ != Stage::warmup; }

 private:
  enum class Stage { warmup, many_before, one, many_after, hold };
  int finish_window(int allowed);
  Settings s_{};
  Stage stage_ = Stage::warmup;
  double elapsed_ = 0;  // s in the current stage
  std::int64_t steps_ = 0;
  double rate_before_ = 0, rate_one_ = 0, rate_many_ = 0;
  int chosen_ = 0, allowed_ = 0;
};

}  // namespace terron
