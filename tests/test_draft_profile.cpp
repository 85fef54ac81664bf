// Where the draft acts (tillage/draft_profile.hpp), against shares computed by hand.
#include <gtest/gtest.h>

#include "tillage/draft_profile.hpp"

using namespace terron;

TEST(DraftProfile, SharesByHand) {
  // Bins of 4 mm from the cutting edge up, the edge 10 mm below the surface: bins 0 and 1 are
  // within one grain diameter of the edge (10 + 5 of 20 N), bin 3 (12 mm up) is above the
  // surface (2 of 20 N); the vertical and side columns do not count.
  const std::vector<std::array<double, 3>> profile = {
      {10.0, 99.0, 1.0}, {5.0, -7.0, 0.0}, {3.0, 0.0, 0.0}, {2.0, 0.0, 5.0}};
  const DraftProfileShares s = draft_profile_shares(profile, 4e-3, 10e-3);
  EXPECT_DOUBLE_EQ(s.total, 20.0);
  EXPECT_DOUBLE_EQ(s.at_edge, 15.0 / 20.0);
  EXPECT_DOUBLE_EQ(s.above_surface, 2.0 / 20.0);
  EXPECT_GT(s.at_edge, kEdgeDominatedShare);  // such a pass warns
}

TEST(DraftProfile, ABinStartingAtTheSurfaceCountsAsAboveIt) {
  // 2 bins of 5 mm, the edge 5 mm deep: the second bin starts at the surface.
  const DraftProfileShares s = draft_profile_shares({{6.0, 0, 0}, {2.0, 0, 0}}, 5e-3, 5e-3);
  EXPECT_DOUBLE_EQ(s.above_surface, 0.25);
  EXPECT_DOUBLE_EQ(s.at_edge, 1.0);
}

TEST(DraftProfile, NoForceGivesZeroSharesNotNaN) {
  const DraftProfileShares s = draft_profile_shares({{0.0, 1, 0}, {0.0, 0, 0}}, 4e-3, 10e-3);
  EXPECT_EQ(s.total, 0.0);
  EXPECT_EQ(s.at_edge, 0.0);
  EXPECT_EQ(s.above_surface, 0.0);
}
