// Same input, same bits: a scenario run twice gives the same state hash, and
// the result does not depend on the number of OpenMP threads.
#include <gtest/gtest.h>
#include <omp.h>

#include "io/scenario.hpp"
#include "scenario_text.hpp"
#include "run/runner.hpp"
#include "run/setup.hpp"

using namespace terron;
using namespace terron::testing;

static std::uint64_t run_small(int threads, int count, int steps) {
  omp_set_num_threads(threads);
  Scenario s = parse_scenario(small_scenario(count), "case.toml");
  World w;
  build_world(s, w);
  apply_stage_start(s, 0, w);
  w.run_steps(steps / 2);
  apply_stage_start(s, 1, w);  // bonds, so bond history is in the hash too
  w.run_steps(steps / 2);
  EXPECT_GT(w.bond_count(), 0u);
  return w.state_hash();
}

TEST(Determinism, SameScenarioTwiceGivesSameStateHash) {
  const auto a = run_small(1, 500, 400);
  const auto b = run_small(1, 500, 400);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, run_small(1, 499, 400));  // the hash does see the state
}

TEST(Determinism, OneAndTwoThreadsGiveTheSameBits) {
  // Large enough that every parallel loop runs on both threads (> kParallelMin items).
  const int n = 6000;
  const auto one = run_small(1, n, 300);
  const auto two = run_small(2, n, 300);
  EXPECT_EQ(one, two);
  omp_set_num_threads(omp_get_num_procs());
}
