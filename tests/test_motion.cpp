// A sphere on an incline: rolling without slip at (5/7) g sin(theta) below the
// slip threshold (tan(theta) < 7/2 mu), sliding at g (sin(theta) - mu cos(theta))
// above it.
#include <gtest/gtest.h>

#include "world_fixtures.hpp"

using namespace terron;
using namespace terron::testing;

static double downhill_acceleration(double theta_deg, double friction_deg, double& spin_ratio) {
  const double th = theta_deg * M_PI / 180.0, r = 1e-3, g = 9.81;
  World w = world_with(soil(friction_deg, 0.3), Vec3(0, 0, -g), 2e-7, 2e-4);
  Wall plane = floor_plane();
  plane.normal = Vec3(-std::sin(th), 0, std::cos(th));
  w.walls = {plane};
  w.p.add(0, r * plane.normal, r, 2650, 0);
  w.prepare();
  // Start at the static overlap, or the sphere bounces off and flies for ms.
  w.p.x[0] -= w.p.m[0] * g * std::cos(th) / w.wall_kn(0, w.walls[0]) * plane.normal;
  const Vec3 down = Vec3(-std::cos(th), 0, -std::sin(th));
  w.run_steps(20000);  // let the contact settle (4 ms)
  const double t1 = w.time, v1 = w.p.v[0].dot(down);
  w.run_steps(50000);  // 10 ms
  const double t2 = w.time, v2 = w.p.v[0].dot(down);
  // Rolling without slip means v = w r about the axis normal x down.
  const Vec3 axis = plane.normal.cross(down);
  spin_ratio = w.p.w[0].dot(axis) * r / v2;
  return (v2 - v1) / (t2 - t1);
}

TEST(Incline, RollsWithoutSlipBelowThreshold) {
  double spin;
  const double a = downhill_acceleration(20.0, 30.0, spin);
  const double expected = 5.0 / 7.0 * 9.81 * std::sin(20.0 * M_PI / 180.0);
  EXPECT_NEAR(a, expected, 5e-3 * expected);
  EXPECT_NEAR(spin, 1.0, 5e-3);  // v = w r about n x down
}

TEST(Incline, SlidesAboveThreshold) {
  double spin;
  const double th = 60.0 * M_PI / 180.0, mu = std::tan(10.0 * M_PI / 180.0);
  const double a = downhill_acceleration(60.0, 10.0, spin);
  const double expected = 9.81 * (std::sin(th) - mu * std::cos(th));
  EXPECT_NEAR(a, expected, 5e-3 * expected);
  EXPECT_GT(std::abs(spin), 0.05);  // it spins up, but slower than rolling
  EXPECT_LT(std::abs(spin), 0.95);
}
