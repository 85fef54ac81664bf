// The Verlet list against brute force, and contact history carried exactly
// through rebuilds, spatial reordering and particle removal.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "world_fixtures.hpp"

using namespace terron;
using namespace terron::testing;

static World random_polydisperse(std::size_t n, double ratio, std::uint64_t seed) {
  World w = world_with(soil(), Vec3::Zero(), 1e-7, 3e-4);
  Rng rng(seed);
  const double rmin = 1e-3, rmax = ratio * rmin;
  const double L = std::cbrt(double(n)) * 2.2 * 0.5 * (rmin + rmax) * 1.5;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = rng.uniform(rmin, rmax);
    Vec3 x(rng.uniform(0, L), rng.uniform(0, L), rng.uniform(0, L));
    w.p.add(std::uint32_t(i), x, r, 2650, 0);
  }
  // Put some particles exactly on cell borders of the grid the list uses
  // (cell size 2 r_max + skin from the lowest corner) and pairs exactly at the
  // cutoff distance's neighbourhood.
  const double h = 2 * w.p.max_radius() + w.nl.skin;
  Vec3 lo = w.p.x[0];
  for (const auto& x : w.p.x) lo = lo.cwiseMin(x);
  for (std::size_t i = 0; i < n / 10; ++i) {
    Vec3& x = w.p.x[i];
    for (int c = 0; c < 3; ++c) x[c] = lo[c] + h * std::floor((x[c] - lo[c]) / h);
  }
  return w;
}

static std::set<std::pair<std::uint32_t, std::uint32_t>> id_pairs(const World& w) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> s;
  for (std::size_t k = 0; k < w.nl.size(); ++k) {
    auto a = w.p.id[w.nl.pi[k]], b = w.p.id[w.nl.pj[k]];
    s.insert({std::min(a, b), std::max(a, b)});
  }
  return s;
}

TEST(NeighbourList, MatchesBruteForceOnPolydisperseSets) {
  for (double ratio : {1.0, 2.0, 3.0}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      World w = random_polydisperse(1500, ratio, seed);
      w.prepare();
      const auto brute = brute_force_pairs(w.p, w.nl.skin);
      std::set<std::pair<std::uint32_t, std::uint32_t>> expected;
      for (auto [i, j] : brute) {
        auto a = w.p.id[i], b = w.p.id[j];
        expected.insert({std::min(a, b), std::max(a, b)});
      }
      const auto got = id_pairs(w);
      EXPECT_EQ(got.size(), w.nl.size()) << "a pair listed twice";
      EXPECT_EQ(got, expected) << "ratio " << ratio << " seed " << seed;
      EXPECT_GT(expected.size(), 500u);
    }
  }
}

// Shear history keyed by identity: f(a, b) = -f(b, a), as the force on the
// first particle from the second.
static Vec3 tagged_shear(std::uint32_t a, std::uint32_t b) {
  const double s = a < b ? 1.0 : -1.0;
  const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
  return s * Vec3(lo * 1e-3 + hi * 1e-7, lo * 1e-5 - hi * 1e-2, 1.0 / (1.0 + lo + 3.0 * hi));
}

TEST(NeighbourList, HistoryCarriedExactlyThroughReorderAndRemoval) {
  // prepare() and remove_particles() both sort the particles spatially, so
  // pairs change index and orientation; the history must follow identities.
  World ref = random_polydisperse(2000, 3.0, 7);
  ref.prepare();
  for (std::size_t k = 0; k < ref.nl.size(); ++k) {
    const auto a = ref.p.id[ref.nl.pi[k]], b = ref.p.id[ref.nl.pj[k]];
    ref.nl.history.shear[k] = tagged_shear(a, b);
    ref.nl.history.flags[k] = kTouching | ((a + b) % 3 == 0 ? kBonded : 0);
    ref.nl.history.delta0[k] = 1e-9 * (a + b);
    ref.nl.history.bond_damage[k] = 1e-4 * (a + b);
  }
  std::vector<char> rm(ref.p.size(), 0);
  std::set<std::uint32_t> removed;
  for (std::size_t i = 0; i < ref.p.size(); i += 10) rm[i] = 1, removed.insert(ref.p.id[i]);
  ref.remove_particles(rm);
  std::size_t checked = 0;
  for (std::size_t k = 0; k < ref.nl.size(); ++k) {
    const auto a = ref.p.id[ref.nl.pi[k]], b = ref.p.id[ref.nl.pj[k]];
    ASSERT_FALSE(removed.count(a) || removed.count(b));
    const Vec3 expected = tagged_shear(a, b);
    ASSERT_EQ(ref.nl.history.shear[k], expected) << a << "-" << b;  // bitwise
    ASSERT_EQ(ref.nl.history.flags[k], kTouching | ((a + b) % 3 == 0 ? kBonded : 0));
    ASSERT_EQ(ref.nl.history.delta0[k], 1e-9 * (a + b));
    ASSERT_EQ(ref.nl.history.bond_damage[k], 1e-4 * (a + b));
    ++checked;
  }
  EXPECT_GT(checked, 800u);
  EXPECT_EQ(ref.nl.bonds_lost_to_stretch, 0u);
}

TEST(NeighbourList, RebuildsOnlyPastHalfTheSkin) {
  World w = world_with(soil(), Vec3::Zero(), 1e-6, 4e-4);
  w.p.add(0, Vec3(0, 0, 0), 1e-3, 2650, 0);
  w.p.add(1, Vec3(5e-3, 0, 0), 1e-3, 2650, 0);
  w.p.v[0] = Vec3(1.0, 0, 0);  // 1 um per step: half the skin after 200 steps
  w.prepare();
  const std::size_t b0 = w.nl.builds;
  w.run_steps(199);
  EXPECT_EQ(w.nl.builds, b0);
  w.run_steps(2);
  EXPECT_EQ(w.nl.builds, b0 + 1);
}
