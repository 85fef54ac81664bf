// src/core: the random generator and the state hash against their authors'
// published values (not against our own output), and their determinism.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/hash.hpp"
#include "core/rng.hpp"

namespace {

using terron::Fnv1a;
using terron::Rng;

// xoshiro256** from the state {1, 2, 3, 4}: the first outputs of Blackman and
// Vigna's reference C code (as quoted in rand_xoshiro's reference test).
TEST(Rng, Xoshiro256StarStarMatchesTheReferenceOutputs) {
  Rng r;
  r.state = {1, 2, 3, 4};
  const std::array<std::uint64_t, 5> want = {11520ull, 0ull, 1509978240ull, 1215971899390074240ull,
                                             1216172134540287360ull};
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_EQ(r.next(), want[k]) << "output " << k;
}

// The seed is spread by splitmix64 (Vigna): from 0, its first outputs are
// 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, 0x06c45d188009454f, 0xf88bb8a8724c81ec.
TEST(Rng, SeedingIsSplitMix64) {
  const Rng r(0);
  EXPECT_EQ(r.state[0], 0xe220a8397b1dcdafull);
  EXPECT_EQ(r.state[1], 0x6e789e6aa1b965f4ull);
  EXPECT_EQ(r.state[2], 0x06c45d188009454full);
  EXPECT_EQ(r.state[3], 0xf88bb8a8724c81ecull);
}

TEST(Rng, SameSeedSameSequenceAndReseedRestartsIt) {
  Rng a(42), b(42), c(43);
  std::vector<std::uint64_t> first;
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t x = a.next();
    first.push_back(x);
    EXPECT_EQ(x, b.next());
    differs = differs || x != c.next();
  }
  EXPECT_TRUE(differs) << "seeds 42 and 43 drew the same 1000 numbers";
  a.reseed(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next(), first[i]) << "draw " << i;
  // The state alone carries the sequence (what a checkpoint stores).
  Rng copy;
  copy.state = b.state;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(copy.next(), b.next());
}

// uniform() is in [0, 1) with mean 1/2 and variance 1/12; uniform(lo, hi) in [lo, hi).
TEST(Rng, UniformHasTheMomentsOfTheUnitInterval) {
  Rng r(7);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  // Standard error of the mean: sqrt(1/12 / n) = 6.5e-4; 5 of them.
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(var, 1.0 / 12, 2e-3);
  for (int i = 0; i < 1000; ++i) {
    const double u = r.uniform(-2.0, 3.0);
    ASSERT_GE(u, -2.0);
    ASSERT_LT(u, 3.0);
  }
}

// FNV-1a's step (xor a byte, multiply by the 64-bit FNV prime) against the
// published 64-bit FNV-1a values, started from FNV's offset basis.
TEST(Fnv1a, StepMatchesThePublishedFnv1a64Values) {
  const auto fnv = [](const std::string& s) {
    Fnv1a h;
    h.h = 14695981039346656037ull;  // FNV-1a 64's offset basis
    h.bytes(s.data(), s.size());
    return h.h;
  };
  EXPECT_EQ(fnv(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv("foobar"), 0x85944171f73967e8ull);
}

// The state hash starts from 1469598103934665603, not FNV's basis
// 14695981039346656037 (a digit short): every behaviour hash in
// tests/behaviour_hashes.json depends on it, so it is pinned here rather than
// corrected.
TEST(Fnv1a, StartsFromItsOwnOffset) { EXPECT_EQ(Fnv1a{}.h, 1469598103934665603ull); }

TEST(Fnv1a, AnyBitFlipOrByteSwapChangesTheHash) {
  std::vector<double> v = {1.0, -2.5, 3.25, 1e-300, 0.0, 7.0};
  Fnv1a base;
  base.vec(v);
  Fnv1a raw;
  raw.bytes(v.data(), v.size() * sizeof(double));
  EXPECT_EQ(base.h, raw.h) << "vec() hashes the vector's bytes";
  unsigned char bytes[sizeof(double) * 6];
  std::memcpy(bytes, v.data(), sizeof bytes);
  for (std::size_t i = 0; i < sizeof bytes; ++i)
    for (int bit = 0; bit < 8; ++bit) {
      unsigned char flipped[sizeof bytes];
      std::memcpy(flipped, bytes, sizeof bytes);
      flipped[i] ^= static_cast<unsigned char>(1u << bit);
      Fnv1a h;
      h.bytes(flipped, sizeof flipped);
      ASSERT_NE(h.h, base.h) << "byte " << i << " bit " << bit;
    }
  std::swap(v[0], v[1]);
  Fnv1a swapped;
  swapped.vec(v);
  EXPECT_NE(swapped.h, base.h) << "the hash depends on the order";
}

}  // namespace

// The thread governor (core/thread_governor.hpp): the rule from the load to a thread count,
// and the two /proc readings it takes the load from.
#include <omp.h>

#include <chrono>
#include <ctime>

#include "core/thread_governor.hpp"

TEST(ThreadGovernor, ThreadsAreTheCoresOtherProcessesLeave) {
  using terron::ThreadGovernor;
  EXPECT_EQ(ThreadGovernor::threads_for(0.0, 2, 2), 2);
  EXPECT_EQ(ThreadGovernor::threads_for(0.4, 2, 2), 2);  // a light neighbour leaves the core
  EXPECT_EQ(ThreadGovernor::threads_for(0.6, 2, 2), 1);  // a busy one takes it
  EXPECT_EQ(ThreadGovernor::threads_for(1.0, 2, 2), 1);
  EXPECT_EQ(ThreadGovernor::threads_for(5.0, 2, 2), 1);   // never fewer than one
  EXPECT_EQ(ThreadGovernor::threads_for(-0.2, 2, 2), 2);  // jiffy rounding: never more than max
  EXPECT_EQ(ThreadGovernor::threads_for(1.0, 16, 8), 8);
  EXPECT_EQ(ThreadGovernor::threads_for(3.0, 16, 16), 13);
}

TEST(ThreadGovernor, StartsFromTheCountAlreadySet) {
  // A run that started on 1 thread beside a busy neighbour must be able to go back to 2:
  // the governor starts from the count set before it, not from the library's default.
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  EXPECT_EQ(terron::ThreadGovernor(2, false).threads(), 1);
  omp_set_num_threads(before);
}

TEST(ThreadGovernor, ReadsTheMachineAndItsOwnCpuTime) {
  long long total0 = 0, idle0 = 0, own0 = 0;
  ASSERT_TRUE(terron::read_machine_cpu(total0, idle0));
  ASSERT_TRUE(terron::read_own_cpu(own0));
  EXPECT_GE(total0, idle0);
  // Busy work until the kernel's own clock (CLOCK_PROCESS_CPUTIME_ID, an independent source)
  // says this process has used 0.3 s more: /proc must then show at least 0.2 s (20 jiffies of
  // 10 ms; one jiffy of rounding at each end). Timed by CPU, not wall, time: on a shared
  // machine 0.3 s of wall time can be 0.15 s of CPU (CI once saw 15 jiffies).
  const auto cpu_seconds = [] {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  };
  const double c0 = cpu_seconds();
  const auto wall0 = std::chrono::steady_clock::now();
  volatile double x = 0;
  while (cpu_seconds() - c0 < 0.3 &&
         std::chrono::steady_clock::now() - wall0 < std::chrono::seconds(30))
    x = x + 1.0;
  ASSERT_GE(cpu_seconds() - c0, 0.3) << "the machine gave this test no CPU for 30 s";
  long long total1 = 0, idle1 = 0, own1 = 0;
  ASSERT_TRUE(terron::read_machine_cpu(total1, idle1));
  ASSERT_TRUE(terron::read_own_cpu(own1));
  EXPECT_GE(own1 - own0, 20);
  EXPECT_GE(total1 - total0, own1 - own0);  // the machine's count includes ours
}

#include "core/block_average.hpp"

namespace {

// x_t = rho x_{t-1} + e_t with unit normal e (Box-Muller): the standard error
// of the mean of n samples is 1 / (sqrt(n) (1 - rho)) for n >> 1 / (1 - rho).
std::vector<double> ar1_series(double rho, std::size_t n, std::uint64_t seed) {
  terron::Rng rng(seed);
  std::vector<double> x(n);
  double v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
    const double e = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
    v = rho * v + e;
    x[i] = v;
  }
  return x;
}

}  // namespace

TEST(BlockAverage, WhiteNoiseGivesSigmaOverRootN) {
  const std::size_t n = 1 << 16;
  const terron::BlockedMean b = terron::blocked_mean(ar1_series(0.0, n, 3));
  const double exact = 1.0 / std::sqrt(double(n));
  // The maximum over levels is biased up by about one level's error (~18 % at 16 blocks).
  EXPECT_GT(b.standard_error, 0.9 * exact);
  EXPECT_LT(b.standard_error, 1.35 * exact);
  EXPECT_TRUE(b.converged);
}

TEST(BlockAverage, CorrelatedSeriesMatchesTheClosedFormAndTheSpreadOfIndependentMeans) {
  const double rho = 0.9;
  const std::size_t n = 1 << 15;
  const double exact = 1.0 / (std::sqrt(double(n)) * (1 - rho));
  // Brute force: the spread of 40 independent series' means.
  double s = 0, s2 = 0, estimates = 0;
  const int series = 40;
  for (int k = 0; k < series; ++k) {
    const terron::BlockedMean b = terron::blocked_mean(ar1_series(rho, n, 100 + k));
    s += b.mean, s2 += b.mean * b.mean, estimates += b.standard_error;
  }
  const double spread = std::sqrt((s2 - s * s / series) / (series - 1));
  // The spread of 40 means is itself known to ~11 %; the estimates to a few %.
  EXPECT_NEAR(spread / exact, 1.0, 0.3);
  EXPECT_GT(estimates / series, 0.9 * exact);
  EXPECT_LT(estimates / series, 1.3 * exact);
  // The naive sd / sqrt(n) is sqrt((1 - rho) / (1 + rho)) = 0.23 of it.
  const terron::BlockedMean one = terron::blocked_mean(ar1_series(rho, n, 7));
  double m = 0, v = 0;
  const std::vector<double> x = ar1_series(rho, n, 7);
  for (double y : x) m += y;
  m /= double(n);
  for (double y : x) v += (y - m) * (y - m);
  EXPECT_LT(std::sqrt(v / double(n - 1) / double(n)), 0.35 * one.standard_error);
}

// The window check (halves_check): steady AR(1) series of 4,096 samples (rho 0.9: a
// correlation time of about 19 samples, each half's error by its own block averages) pass it
// in at least 38 of 40 seeds (the rule's false alarm rate is ~0.3 % for exact errors; the
// block-average maximum is a little conservative); the same series with the second
// half shifted by 6 of its halves' combined standard errors fails it, and the halves' means are
// the plain means of the two halves (hand sums).
TEST(BlockAverage, HalvesCheckPassesASteadySeriesAndFlagsAStepInIt) {
  const std::size_t n = 4096;
  int flagged = 0;
  for (int k = 0; k < 40; ++k) {
    const terron::HalvesCheck h = terron::halves_check(ar1_series(0.9, n, 300 + k));
    ASSERT_TRUE(h.known);
    flagged += !h.agree;
  }
  EXPECT_LE(flagged, 2);
  std::vector<double> x = ar1_series(0.9, n, 77);
  const terron::HalvesCheck steady = terron::halves_check(x);
  const double se = std::hypot(steady.first.standard_error, steady.second.standard_error);
  for (std::size_t i = n / 2; i < n; ++i) x[i] += 6.0 * se;
  const terron::HalvesCheck step = terron::halves_check(x);
  double s1 = 0, s2 = 0;
  for (std::size_t i = 0; i < n; ++i) (i < n / 2 ? s1 : s2) += x[i];
  EXPECT_NEAR(step.first.mean, s1 / double(n / 2), 1e-12);
  EXPECT_NEAR(step.second.mean, s2 / double(n / 2), 1e-12);
  EXPECT_FALSE(step.agree);
  EXPECT_GT(step.gap_sigmas, 3.0);
  EXPECT_FALSE(terron::halves_check(std::vector<double>(20, 1.0)).known);  // 10 a half
  EXPECT_TRUE(terron::halves_check(std::vector<double>(20, 1.0)).agree);
}

TEST(BlockAverage, ASeriesShorterThanItsCorrelationTimeIsALowerBound) {
  // rho 0.999: a correlation time of ~2,000 samples in 1,024 samples.
  const terron::BlockedMean b = terron::blocked_mean(ar1_series(0.999, 1024, 5));
  EXPECT_FALSE(b.converged);
  EXPECT_LT(b.standard_error, 1.0 / (std::sqrt(1024.0) * 0.001));
  EXPECT_TRUE(std::isnan(terron::blocked_mean(std::vector<double>(15, 1.0)).standard_error));
}

#include <mutex>
#include <stdexcept>

#include "core/side_by_side.hpp"

using terron::run_side_by_side;
using terron::side_by_side_plan;
using terron::SideBySidePlan;

TEST(SideBySide, PlanGivesOneRunPerThreadAndSharesTheRest) {
  const auto plan = [](std::size_t tasks, int threads) {
    const SideBySidePlan p = side_by_side_plan(tasks, threads);
    return std::array<int, 2>{p.jobs, p.threads_per_job};
  };
  EXPECT_EQ(plan(4, 1), (std::array<int, 2>{1, 1}));  // one thread: one at a time
  EXPECT_EQ(plan(4, 2), (std::array<int, 2>{2, 1}));
  EXPECT_EQ(plan(4, 8), (std::array<int, 2>{4, 2}));  // four runs, two threads each
  EXPECT_EQ(plan(3, 8), (std::array<int, 2>{3, 2}));  // 8 / 3 rounded down
  EXPECT_EQ(plan(1, 2), (std::array<int, 2>{1, 2}));  // one run keeps both threads
  EXPECT_EQ(plan(0, 2), (std::array<int, 2>{1, 2}));
  EXPECT_EQ(plan(4, 0), (std::array<int, 2>{1, 1}));
}

TEST(SideBySide, EveryTaskRunsOnceOnItsTeamAndTheLowestFailureIsRethrown) {
  for (int jobs : {1, 2, 3}) {
    const SideBySidePlan plan{jobs, 2};
    std::vector<int> runs(7, 0), team(7, 0);
    std::mutex mu;
    run_side_by_side(runs.size(), plan, [&](std::size_t k) {
      std::lock_guard<std::mutex> lock(mu);
      ++runs[k];
      team[k] = omp_get_max_threads();
    });
    EXPECT_EQ(runs, std::vector<int>(7, 1)) << jobs << " jobs";
    // Side by side each run gets the plan's team; alone, the caller's own.
    if (jobs > 1) {
      EXPECT_EQ(team, std::vector<int>(7, 2));
    }
  }
  // Tasks 2 and 3 fail: the error of 2 comes back, whichever thread saw its own first.
  for (int jobs : {1, 2}) {
    try {
      run_side_by_side(5, SideBySidePlan{jobs, 1}, [](std::size_t k) {
        if (k == 2 || k == 3) throw std::runtime_error("task " + std::to_string(k));
      });
      ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "task 2") << jobs << " jobs";
    }
  }
}
