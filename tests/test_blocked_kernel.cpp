// The vectorised (blocked) pair kernel against the scalar law it restates:
// the same forces, torques and springs to round-off on a random dense packing
// with random velocities, spins, springs, sliding contacts and fixed particles.
#include <gtest/gtest.h>

#include "world_fixtures.hpp"

using namespace terron;
using namespace terron::testing;

static World packing(bool blocked) {
  World w = world_with(soil(25, 0.3), Vec3(0, 0, -9.81), 1e-7, 3e-4);
  w.blocked_kernel = blocked;
  Rng rng(21);
  const int n = 18;  // 18^3 = 5832 particles: every parallel loop is split too
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 x = Vec3(i, j, k) * 2.0e-3 + Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1),
                                                     rng.uniform(-1, 1)) * 5e-5;
        w.p.add(std::uint32_t(w.p.size()), x, rng.uniform(0.98e-3, 1.06e-3), 2650, 0);
        w.p.v.back() = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * 0.05;
        w.p.w.back() = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * 30.0;
      }
  for (std::size_t i = 0; i < w.p.size(); i += 97) w.p.set_mobility(i, Mobility::fixed);
  w.prepare();
  for (std::size_t k = 0; k < w.nl.size(); ++k)  // loaded springs, some past the cap
    w.nl.history.shear[k] = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) *
                            (k % 3 == 0 ? 1.0 : 1e-3);
  return w;
}

TEST(BlockedKernel, MatchesTheScalarLawToRoundOff) {
  World a = packing(true), b = packing(false);
  for (int s = 0; s < 20; ++s) {
    a.step();
    b.step();
  }
  ASSERT_GT(a.contact_count(), 5000u);
  ASSERT_EQ(a.contact_count(), b.contact_count());
  double fmax = 0, df = 0, dt = 0, tmax = 0, dv = 0, vmax = 0;
  for (std::size_t i = 0; i < a.p.size(); ++i) {
    fmax = std::max(fmax, b.p.f[i].norm());
    tmax = std::max(tmax, b.p.t[i].norm());
    vmax = std::max(vmax, b.p.v[i].norm());
    df = std::max(df, (a.p.f[i] - b.p.f[i]).norm());
    dt = std::max(dt, (a.p.t[i] - b.p.t[i]).norm());
    dv = std::max(dv, (a.p.v[i] - b.p.v[i]).norm());
  }
  EXPECT_LT(df, 1e-9 * fmax);
  EXPECT_LT(dt, 1e-9 * tmax);
  EXPECT_LT(dv, 1e-12 * vmax);
  double smax = 0, ds = 0;
  for (std::size_t k = 0; k < a.nl.size(); ++k) {
    smax = std::max(smax, b.nl.history.shear[k].norm());
    ds = std::max(ds, (a.nl.history.shear[k] - b.nl.history.shear[k]).norm());
  }
  EXPECT_LT(ds, 1e-9 * smax);
  EXPECT_GT(df, 0.0);  // they are different code paths (else the test tests nothing)
}
