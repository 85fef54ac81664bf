// The draft over several beds (tillage/mean_over_beds.hpp) against a hand
// computation, and the sampling behaviour it promises: its 90 % interval
// holds the true mean about 90 % of the time.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tillage/mean_over_beds.hpp"

using terron::mean_over_beds;
using terron::MeanOverBeds;

TEST(MeanOverBeds, FourBedsByHand) {
  // 10, 12, 14, 16 N: mean 13; squares about it 9 + 1 + 1 + 9 = 20, sd sqrt(20 / 3) =
  // 2.5820; standard error 2.5820 / 2 = 1.2910; t_95 with 3 degrees of freedom 2.353.
  const MeanOverBeds m = mean_over_beds({10, 12, 14, 16});
  EXPECT_EQ(m.beds, 4u);
  EXPECT_DOUBLE_EQ(m.mean, 13.0);
  EXPECT_NEAR(m.standard_error, 1.29099, 1e-5);
  EXPECT_NEAR(m.half_width_90, 2.353 * 1.29099, 1e-4);
}

TEST(MeanOverBeds, OneBedHasNoSpreadToGiveAnError) {
  const MeanOverBeds m = mean_over_beds({539.3});
  EXPECT_DOUBLE_EQ(m.mean, 539.3);
  EXPECT_TRUE(std::isnan(m.standard_error));
  EXPECT_TRUE(std::isnan(m.half_width_90));
  EXPECT_TRUE(std::isnan(mean_over_beds({}).standard_error));
}

// 20,000 draws of 4 normal "beds" (mean 500 N, sd 50 N): the interval misses 500 N in
// 10 % of them; binomial sd of that share sqrt(0.1 0.9 / 20000) = 0.21 %, band +-1 %.
TEST(MeanOverBeds, NinetyPercentIntervalCoversNinetyPercent) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> bed(500.0, 50.0);
  int covered = 0;
  const int trials = 20000;
  for (int k = 0; k < trials; ++k) {
    const MeanOverBeds m = mean_over_beds({bed(rng), bed(rng), bed(rng), bed(rng)});
    if (std::abs(m.mean - 500.0) <= m.half_width_90) ++covered;
  }
  EXPECT_NEAR(double(covered) / trials, 0.90, 0.01);
}
