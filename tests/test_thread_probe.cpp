// The measured thread choice (core/thread_probe.hpp) on synthetic scenes whose
// step rate on one thread and on two is known: it must end on the faster
// count, lose little to its own measuring, and follow a scene that changes.
#include <gtest/gtest.h>

#include <functional>

#include "core/thread_probe.hpp"

using terron::ThreadProbe;

namespace {

// Runs `seconds` of a scene whose rate (steps/s) on n threads at time t is rate(n, t), fed to
// the probe 16 steps at a time with two threads allowed; returns the steps done.
double run_scene(ThreadProbe& probe, double seconds, const std::function<double(int, double)>& rate,
                 double t0 = 0) {
  int threads = 2;
  double t = t0, steps = 0;
  while (t < t0 + seconds) {
    const double dt = 16.0 / rate(threads, t);
    t += dt, steps += 16;
    threads = probe.update(16, dt, 2);
  }
  return steps;
}

}  // namespace

TEST(ThreadProbe, ChoosesOneThreadWhereItStepsFaster) {
  // The paper compression's start: 1,900 steps/s on one thread, 1,310 on two.
  ThreadProbe probe;
  const auto rate = [](int n, double) { return n == 1 ? 1900.0 : 1310.0; };
  const double steps = run_scene(probe, 60.0, rate);
  EXPECT_EQ(probe.chosen(), 1);
  EXPECT_NEAR(probe.rate_one(), 1900.0, 1.0);
  EXPECT_NEAR(probe.rate_allowed(), 1310.0, 1.0);
  // The first 0.5 s and the measuring windows at two threads cost a little: within 3 % of
  // one thread all along (60 s of it).
  EXPECT_GT(steps, 0.97 * 1900.0 * 60.0);
}

TEST(ThreadProbe, KeepsTwoThreadsWhereTheyStepFaster) {
  // The main tillage job: 1.47x on two threads.
  ThreadProbe probe;
  const auto rate = [](int n, double) { return n == 1 ? 1000.0 : 1470.0; };
  const double steps = run_scene(probe, 60.0, rate);
  EXPECT_EQ(probe.chosen(), 2);
  EXPECT_GT(steps, 0.99 * 1470.0 * 60.0);  // three 0.25 s windows a minute, one at 1 thread
}

TEST(ThreadProbe, AGainWithinTheMarginKeepsTheAllowedCount) {
  ThreadProbe probe;  // margin 5 %: one thread 3 % faster is noise
  run_scene(probe, 5.0, [](int n, double) { return n == 1 ? 1030.0 : 1000.0; });
  EXPECT_EQ(probe.chosen(), 2);
}

TEST(ThreadProbe, ADriftingCostIsBracketed) {
  // A scene that speeds up as it runs (a bed's grains coming to rest), every rate rising 2x
  // a second, two threads always 1.1x one. The one-thread window (0.75-1.0 s) against the
  // two-thread window before it (0.5-0.75 s) alone reads about 2,750 against 2,475 steps/s
  // and would choose one thread; bracketed by the window after it (about 3,575) it does not.
  ThreadProbe probe;
  const auto rate = [](int n, double t) { return (n == 1 ? 1000.0 : 1100.0) * (1.0 + 2.0 * t); };
  run_scene(probe, 1.5, rate);
  EXPECT_EQ(probe.chosen(), 2);
  EXPECT_GT(probe.rate_one(), 1.05 * 2475.0);  // the naive comparison would have chosen 1
}

TEST(ThreadProbe, FollowsASceneThatChangesAfterTheHold) {
  // Two threads faster for the first 30 s (a large bed settling), then one (a small pass).
  ThreadProbe probe;
  const auto rate = [](int n, double t) {
    const bool late = t > 30.0;
    return n == 1 ? 1000.0 : (late ? 600.0 : 1500.0);
  };
  run_scene(probe, 30.0, rate);
  EXPECT_EQ(probe.chosen(), 2);
  run_scene(probe, 25.0, rate, 30.0);  // within one hold (20 s) and three windows
  EXPECT_EQ(probe.chosen(), 1);
}

TEST(ThreadProbe, OneAllowedThreadIsNotMeasured) {
  ThreadProbe probe;
  for (int k = 0; k < 1000; ++k) EXPECT_EQ(probe.update(16, 0.01, 1), 1);
  EXPECT_EQ(probe.chosen(), 0);
  EXPECT_FALSE(probe.measuring());
  // Allowed two again (the neighbour left): measured afresh, starting on two.
  EXPECT_EQ(probe.update(16, 0.01, 2), 2);
}
