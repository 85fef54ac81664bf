// Same input, same bits: a scenario run twice gives the same state hash, and
// the result does not depend on the number of OpenMP threads.
#include <gtest/gtest.h>
#include <omp.h>

#include "io/scenario.hpp"
#include "run/runner.hpp"
#include "run/setup.hpp"
#include "scenario_text.hpp"
#include "world_fixtures.hpp"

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
  // (The falling cloud has few contacts: the dense lattice below covers the pair loops.)
  const int n = 6000;
  const auto one = run_small(1, n, 300);
  const auto two = run_small(2, n, 300);
  EXPECT_EQ(one, two);
  omp_set_num_threads(omp_get_num_procs());
}

// A bonded lattice squeezed 2 % below touching, so that every pair of neighbours
// interacts from the first step: 8,000 grains, ~23,000 bonded pairs, far above kParallelMin,
// so the pair law, the two-thread gather of the pair forces and the integration all run on
// both threads. Random starting velocities break the lattice's symmetry.
struct LatticeRun {
  bool lane_law = true;   // World::lane_law
  bool periodic = false;  // periodic in x, across the lattice's width
  bool records = true;    // the lane kernel reads particle records (World::pair_records_up_to)
};

static std::uint64_t run_dense_lattice(int threads, std::size_t* contacts, LatticeRun how = {},
                                       std::size_t* bonds_broken = nullptr) {
  omp_set_num_threads(threads);
  Material m = soil(20.0, 0.3);
  m.cohesion = 50e3;
  m.tensile_strength = 50e3;
  World w = world_with(m, Vec3(0, 0, -9.81), 2e-7, 2e-4);
  w.model.cohesion = CohesionModel::bond;
  const double r = 1.0e-3, a = 0.98 * 2 * r;
  Rng rng(11);
  std::uint32_t id = 0;
  for (int iz = 0; iz < 20; ++iz)
    for (int iy = 0; iy < 20; ++iy)
      for (int ix = 0; ix < 20; ++ix) {
        w.p.add(id++, Vec3(ix * a, iy * a, r + iz * a), r * (1.0 + 0.01 * rng.uniform()), m.density,
                0);
        w.p.v.back() = 0.05 * Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
      }
  w.walls.push_back(floor_plane());
  w.lane_law = how.lane_law;
  w.pair_records_up_to = how.records ? w.p.size() : 0;
  if (how.periodic) w.periodic = PeriodicAxis{0, -0.5 * a, 19.5 * a};
  w.prepare();
  const std::size_t bonds = w.form_bonds();
  w.run_steps(200);
  *contacts = w.contact_count();
  if (bonds_broken) *bonds_broken = bonds - w.bond_count();
  return w.state_hash();
}

TEST(Determinism, DenseBondedLatticeOneAndTwoThreadsGiveTheSameBits) {
  for (bool records : {true, false}) {
    std::size_t c1 = 0, c2 = 0;
    const auto one = run_dense_lattice(1, &c1, {true, false, records});
    const auto two = run_dense_lattice(2, &c2, {true, false, records});
    EXPECT_GT(c2, std::size_t(4 * kParallelMin));
    EXPECT_EQ(c1, c2);
    EXPECT_EQ(one, two) << "records " << records;
  }
  omp_set_num_threads(omp_get_num_procs());
}

// The pair law on lanes of pairs (contact/law_batch.hpp) against one at a time,
// on the squeezed bonded lattice whose bonds break as it springs apart, with and
// without a periodic axis, the lanes gathered from particle records and from the
// store's arrays: the same bits (the lanes' own test compares the law on every
// branch; this one the kernel's gathers, the in-contact pass eight pairs at a
// time, the tail batch, the history and, on one thread, the forces added as the
// kernel goes instead of the scatter's pass).
TEST(Determinism, DenseBondedLatticePairsInLanesGiveTheBitsOfOneAtATime) {
  for (bool periodic : {false, true}) {
    std::size_t c1 = 0, broken1 = 0;
    const auto one = run_dense_lattice(1, &c1, {false, periodic}, &broken1);
    for (bool records : {true, false}) {
      std::size_t c4 = 0, broken4 = 0;
      const auto four = run_dense_lattice(1, &c4, {true, periodic, records}, &broken4);
      EXPECT_EQ(c1, c4);
      EXPECT_EQ(broken1, broken4);
      EXPECT_GT(broken4, 100u) << "the lattice should break bonds (periodic " << periodic << ")";
      EXPECT_EQ(one, four) << "periodic " << periodic << ", records " << records;
    }
  }
  omp_set_num_threads(omp_get_num_procs());
}
