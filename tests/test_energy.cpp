// Conservation: an undamped, frictionless dense packing in a closed box keeps
// its total energy (kinetic + elastic) over 10^4 steps, and velocity Verlet's
// energy error falls at second order with the time step.
#include <gtest/gtest.h>

#include "world_fixtures.hpp"

using namespace terron;
using namespace terron::testing;

static World dense_box(double dt_fraction) {
  World w = world_with(soil(30, 0.0), Vec3::Zero(), 1.0, 4e-4);
  w.model.damping = DampingModel::none;
  w.model.tangential = TangentialModel::none;
  Rng rng(11);
  const int n = 6;
  const double r0 = 1e-3, a = 2 * r0 * 0.995;  // compressed: contacts never open
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 x = Vec3(i, j, k) * a + Vec3::Constant(r0);
        w.p.add(std::uint32_t(w.p.size()), x, r0 * rng.uniform(0.998, 1.0), 2650, 0);
        w.p.v.back() = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * 0.05;
      }
  const double L = (n - 1) * a + 2 * r0 * 0.995;
  for (int c = 0; c < 3; ++c) {
    Wall lo = floor_plane(), hi = floor_plane();
    lo.normal = Vec3::Unit(c);
    lo.origin = Vec3::Zero();
    hi.normal = -Vec3::Unit(c);
    hi.origin = Vec3::Unit(c) * L;
    w.walls.push_back(lo);
    w.walls.push_back(hi);
  }
  w.prepare();
  w.dt = dt_fraction * w.critical_time_step();
  return w;
}

static double max_energy_error(double dt_fraction, double duration, int& steps) {
  World w = dense_box(dt_fraction);
  const double e0 = w.energy().total();
  steps = int(std::llround(duration / w.dt));
  double worst = 0;
  for (int s = 0; s < steps; ++s) {
    w.step();
    if (s % 10 == 0) worst = std::max(worst, std::abs(w.energy().total() - e0) / e0);
  }
  EXPECT_EQ(w.contact_count(), 540u);  // every lattice bond stays closed
  return worst;
}

TEST(Energy, ConservedAndSecondOrderInTimeStep) {
  World probe = dense_box(0.05);
  const double duration = 1e4 * probe.dt;
  int steps1 = 0, steps2 = 0;
  const double e1 = max_energy_error(0.05, duration, steps1);
  const double e2 = max_energy_error(0.025, duration, steps2);
  EXPECT_EQ(steps1, 10000);
  // Stated tolerance: 1e-3 of the total energy at 5 % of the critical step.
  EXPECT_LT(e1, 1e-3);
  const double order = std::log2(e1 / e2);
  EXPECT_GT(order, 1.7) << "e(dt) = " << e1 << ", e(dt/2) = " << e2;
  EXPECT_LT(order, 2.3) << "e(dt) = " << e1 << ", e(dt/2) = " << e2;
}
