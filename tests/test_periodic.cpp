// Periodic sides (core/periodic.hpp): the neighbour list against brute force
// through the nearest image, a contact across the seam against the same
// contact away from it (the seam must be invisible), momentum through many
// crossings, and the tool-placement rule of a periodic tillage bed.
#include <gtest/gtest.h>

#include <set>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "tillage/tillage_pass.hpp"
#include "world_fixtures.hpp"

using namespace terron;
using namespace terron::testing;

namespace {

using IdPairs = std::set<std::pair<std::uint32_t, std::uint32_t>>;

IdPairs listed(const World& w) {
  IdPairs s;
  for (std::size_t k = 0; k < w.nl.size(); ++k) {
    const auto a = w.p.id[w.nl.pi[k]], b = w.p.id[w.nl.pj[k]];
    s.insert({std::min(a, b), std::max(a, b)});
  }
  return s;
}

// n grains of radius 1-2 mm in a box of side L, periodic in y over [0, Ly)
// (overlapping: for the pair search only).
World periodic_cloud(std::size_t n, double L, double Ly, std::uint64_t seed) {
  World w = world_with(soil(), Vec3::Zero(), 1e-7, 3e-4);
  w.periodic.axis = 1;
  w.periodic.lo = 0.0;
  w.periodic.hi = Ly;
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i)
    w.p.add(std::uint32_t(i), Vec3(rng.uniform(0, L), rng.uniform(0, Ly), rng.uniform(0, L)),
            rng.uniform(1e-3, 2e-3), 2650, 0);
  return w;
}

}  // namespace

// Every pair within reach through the nearest image, each once; periods of
// 2.3 and 8 cells (the first has fewer than 3 cells across: neighbours coincide).
TEST(Periodic, PairsMatchBruteForceThroughTheNearestImage) {
  for (double Ly : {0.0105, 0.036}) {
    World w = periodic_cloud(1200, 0.04, Ly, 7);
    w.prepare();
    IdPairs expected;
    std::size_t across = 0;
    for (auto [i, j] : brute_force_pairs(w.p, w.nl.skin, w.periodic)) {
      const auto a = w.p.id[i], b = w.p.id[j];
      expected.insert({std::min(a, b), std::max(a, b)});
      across += std::abs(w.p.x[j].y() - w.p.x[i].y()) > 0.5 * Ly;
    }
    const IdPairs got = listed(w);
    EXPECT_EQ(got.size(), w.nl.size()) << "a pair listed twice, period " << Ly;
    EXPECT_EQ(got, expected) << "period " << Ly;
    EXPECT_GT(across, 50u) << "the test must have pairs across the seam";
  }
  // A period of less than twice the reach would let two images of one pair touch.
  World w = periodic_cloud(50, 0.04, 0.007, 1);
  EXPECT_THROW(w.prepare(), std::invalid_argument);
}

// A bonded pair, pressed and sheared, that travels through the seam (4 mm in
// y over the run, so both grains cross it) gives step by step the same forces
// and motion as the same pair half a period away: to 1e-9 of the largest
// force and 1e-10 m (round-off differs: the coordinates differ). Positions
// stay inside the period.
TEST(Periodic, BondedPairThroughTheSeamIsTheSamePair) {
  auto pair_world = [](double y0) {
    Material m = soil(20.0, 0.1);
    m.cohesion = 1e7;
    m.tensile_strength = 1e7;
    World w = world_with(m, Vec3::Zero(), 2e-7, 3e-4);
    w.model.cohesion = CohesionModel::bond;
    w.model.bond_distance_factor = 1.05;
    w.periodic.axis = 1;
    w.periodic.lo = -0.01;
    w.periodic.hi = 0.01;
    w.p.add(0, Vec3(0, y0 - 2.14e-3, 0), 1e-3, 2650, 0);
    w.p.add(1, Vec3(0.2e-3, y0, 0.1e-3), 1.2e-3, 2650, 0);
    for (auto& x : w.p.x) w.periodic.wrap(x);
    w.p.v[0] = Vec3(0.02, 5.05, 0.01);
    w.p.v[1] = Vec3(-0.01, 4.95, 0.0);
    w.p.w[0] = Vec3(0, 0, 30.0);
    w.prepare();
    w.form_bonds();
    return w;
  };
  World seam = pair_world(-0.01 - 1.5e-3);  // 1.5 mm and 3.6 mm before the seam at y = +-0.01
  World mid = pair_world(-1.5e-3);
  auto by_id = [](const World& w, std::uint32_t id) {
    return w.p.id[0] == id ? std::size_t(0) : std::size_t(1);
  };
  ASSERT_EQ(seam.bond_count(), 1u);
  const double start_y0 = seam.p.x[by_id(seam, 0)].y(), start_y1 = seam.p.x[by_id(seam, 1)].y();
  bool wrapped0 = false, wrapped1 = false;
  double fmax = 0;
  for (int s = 0; s < 4000; ++s) {
    seam.step();
    mid.step();
    for (std::uint32_t id : {0u, 1u}) {
      const std::size_t i = by_id(seam, id), k = by_id(mid, id);
      fmax = std::max(fmax, mid.p.f[k].norm());
      const Vec3 d = seam.periodic.nearest(seam.p.x[i] - mid.p.x[k] - Vec3(0, 0.01, 0));
      ASSERT_LT(d.norm(), 1e-10) << "step " << s << " grain " << id;
      ASSERT_LT((seam.p.f[i] - mid.p.f[k]).norm(), 1e-9 * std::max(1e-3, fmax)) << "step " << s;
      ASSERT_GE(seam.p.x[i].y(), -0.01);
      ASSERT_LT(seam.p.x[i].y(), 0.01);
    }
    wrapped0 = wrapped0 || seam.p.x[by_id(seam, 0)].y() < start_y0;
    wrapped1 = wrapped1 || seam.p.x[by_id(seam, 1)].y() < start_y1;
  }
  EXPECT_TRUE(wrapped0 && wrapped1) << "both grains must cross the seam";
  EXPECT_EQ(seam.bond_count(), 1u);
  EXPECT_GT(fmax, 1e-2) << "the bond must carry load";
  EXPECT_GT(seam.nl.builds, 5u);
}

// A gas of 144 colliding frictional grains (1-1.5 mm, on a 3.2 mm lattice,
// +-3 m/s) with no walls and no gravity: momentum is conserved to round-off
// through many seam crossings.
TEST(Periodic, MomentumConservedThroughManyCrossings) {
  World w = world_with(soil(25.0, 0.05), Vec3::Zero(), 2e-7, 3e-4);
  const double a = 3.2e-3;
  w.periodic.axis = 1;
  w.periodic.lo = 0.0;
  w.periodic.hi = 4 * a;
  Rng rng(5);
  std::uint32_t id = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 6; ++k) {
        w.p.add(id, Vec3(i * a, j * a, k * a), rng.uniform(1e-3, 1.5e-3), 2650, 0);
        w.p.v[id] = Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
        ++id;
      }
  w.prepare();
  auto momentum = [&] {
    Vec3 m = Vec3::Zero();
    for (std::size_t i = 0; i < w.p.size(); ++i) m += w.p.m[i] * w.p.v[i];
    return m;
  };
  const Vec3 m0 = momentum();
  double scale = 0;
  for (std::size_t i = 0; i < w.p.size(); ++i) scale += w.p.m[i] * w.p.v[i].norm();
  std::vector<double> prev(w.p.size());
  for (std::size_t i = 0; i < w.p.size(); ++i) prev[w.p.id[i]] = w.p.x[i].y();
  std::size_t crossings = 0, collisions = 0;
  for (int s = 0; s < 15000; ++s) {
    w.step();
    collisions += w.contact_count();
    for (std::size_t i = 0; i < w.p.size(); ++i) {
      const double y = w.p.x[i].y();
      crossings += std::abs(y - prev[w.p.id[i]]) > 0.5 * w.periodic.length();
      prev[w.p.id[i]] = y;
    }
  }
  EXPECT_GT(crossings, 40u);
  EXPECT_GT(collisions, 1000u) << "contact-steps: the gas must collide";
  EXPECT_LT((momentum() - m0).norm(), 1e-12 * scale);
}

// The tool either spans the period with a grain's reach to spare or stands
// that far clear of both edges; a tool over one edge would meet grains its
// image should meet, and is refused naming the mesh.
TEST(Periodic, ToolMustSpanThePeriodOrClearItsEdges) {
  const double W = 0.1, reach = 0.005;
  auto box = [](double y0, double y1) {
    Aabb b;
    b.min = Vec3(0, y0, 0);
    b.max = Vec3(0.1, y1, 0.1);
    return b;
  };
  EXPECT_NO_THROW(check_tool_in_period(box(-0.1, 0.1), W, reach, "blade.stl"));
  EXPECT_NO_THROW(check_tool_in_period(box(-0.01, 0.01), W, reach, "tine.stl"));
  try {
    check_tool_in_period(box(-0.05, 0.05), W, reach, "blade_as_wide.stl");
    FAIL() << "a tool as wide as the period was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("blade_as_wide.stl"), std::string::npos) << m;
    EXPECT_NE(m.find("periodic"), std::string::npos) << m;
  }
  EXPECT_THROW(check_tool_in_period(box(-0.048, 0.02), W, reach, "x.stl"), Error);
}
