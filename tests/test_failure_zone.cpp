// The bin against the wedge's failure zone (tillage/failure_zone.hpp), by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "tillage/failure_zone.hpp"

using namespace terron;

TEST(FailureZone, TheMainJobsBinHoldsIt) {
  // The edge ends at 0.10 + 0.25 m, 50 mm deep; beta 45 deg: the rupture plane surfaces 50 mm
  // ahead, at 0.40 m, short of 0.50 m less a 10 mm grain.
  const FailureZoneFit f = failure_zone_fit(0.35, 0.05, 45.0, 0.50, 0.01);
  EXPECT_NEAR(f.reach_m, 0.40, 1e-12);
  EXPECT_NEAR(f.limit_m, 0.49, 1e-12);
  EXPECT_TRUE(f.holds);
}

TEST(FailureZone, AShortBinOrAShallowPlaneDoesNot) {
  // The same pass in a 0.40 m bin: 0.40 against 0.39.
  EXPECT_FALSE(failure_zone_fit(0.35, 0.05, 45.0, 0.40, 0.01).holds);
  // beta 30 deg reaches d cot 30 = 86.6 mm ahead: 0.4366 m, beyond 0.43.
  const FailureZoneFit f = failure_zone_fit(0.35, 0.05, 30.0, 0.44, 0.01);
  EXPECT_NEAR(f.reach_m, 0.35 + 0.05 * std::sqrt(3.0), 1e-12);
  EXPECT_FALSE(f.holds);
}
