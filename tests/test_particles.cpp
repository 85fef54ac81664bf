// src/particles: the particle store's masses and inertias against the solid
// sphere's closed forms, and its reorderings keeping every array together.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "particles/particle_store.hpp"

namespace {

using terron::Mobility;
using terron::ParticleStore;
using terron::Vec3;

TEST(ParticleStore, MassAndInertiaOfASolidSphere) {
  ParticleStore p;
  // A 0.1 m quartz sphere: m = 2650 kg/m^3 * 4/3 pi (0.1 m)^3 = 11.100294042683938 kg,
  // I = 2/5 m r^2 = 0.04440117617073575 kg m^2.
  p.add(7, Vec3(1, 2, 3), 0.1, 2650.0, 2);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NEAR(p.m[0], 11.100294042683938, 1e-12);
  EXPECT_NEAR(p.inv_m[0], 1 / 11.100294042683938, 1e-14);
  EXPECT_NEAR(p.inv_I[0], 1 / 0.04440117617073575, 1e-10);
  EXPECT_EQ(p.id[0], 7u);
  EXPECT_EQ(p.material[0], 2);
  EXPECT_EQ(p.mobility[0], Mobility::free);
  EXPECT_EQ(p.x[0], Vec3(1, 2, 3));
  EXPECT_EQ(p.v[0], Vec3::Zero());
  EXPECT_EQ(p.w[0], Vec3::Zero());
  EXPECT_EQ(p.f[0], Vec3::Zero());
  EXPECT_EQ(p.t[0], Vec3::Zero());
  // Mass scales with r^3: half the radius, an eighth of the mass.
  p.add(8, Vec3::Zero(), 0.05, 2650.0, 2);
  EXPECT_NEAR(p.m[1], p.m[0] / 8, 1e-14);
  EXPECT_DOUBLE_EQ(p.min_mass(), p.m[1]);
  EXPECT_DOUBLE_EQ(p.min_radius(), 0.05);
  EXPECT_DOUBLE_EQ(p.max_radius(), 0.1);
}

TEST(ParticleStore, EmptyStoreHasZeroExtremes) {
  const ParticleStore p;
  EXPECT_EQ(p.size(), 0u);
  EXPECT_EQ(p.min_radius(), 0.0);
  EXPECT_EQ(p.max_radius(), 0.0);
  EXPECT_EQ(p.min_mass(), 0.0);
}

TEST(ParticleStore, FixingAParticleStopsItAndFreeingRestoresItsInverseMass) {
  ParticleStore p;
  p.add(0, Vec3::Zero(), 0.01, 1000.0, 0);
  p.v[0] = Vec3(1, 0, 0);
  p.w[0] = Vec3(0, 0, 5);
  const double m = 1000.0 * 4.0 / 3.0 * M_PI * 1e-6;
  p.set_mobility(0, Mobility::fixed);
  EXPECT_EQ(p.mobility[0], Mobility::fixed);
  EXPECT_EQ(p.inv_m[0], 0.0);
  EXPECT_EQ(p.inv_I[0], 0.0);
  EXPECT_EQ(p.v[0], Vec3::Zero());
  EXPECT_EQ(p.w[0], Vec3::Zero());
  EXPECT_NEAR(p.m[0], m, 1e-15) << "the mass itself is kept";
  p.set_mobility(0, Mobility::free);
  EXPECT_NEAR(p.inv_m[0], 1 / m, 1e-9);
  EXPECT_NEAR(p.inv_I[0], 1 / (0.4 * m * 1e-4), 1e-3);
}

// Three particles told apart in every array.
ParticleStore three() {
  ParticleStore p;
  for (int i = 0; i < 3; ++i) {
    p.add(100 + i, Vec3(i, 0, 0), 0.01 * (i + 1), 1000.0, static_cast<std::uint16_t>(i));
    p.v[i] = Vec3(0, i, 0);
    p.w[i] = Vec3(0, 0, i);
    p.f[i] = Vec3(i, i, 0);
    p.t[i] = Vec3(0, i, i);
  }
  p.set_mobility(1, Mobility::fixed);
  return p;
}

void expect_particle(const ParticleStore& p, std::size_t k, int i) {
  const ParticleStore ref = three();
  EXPECT_EQ(p.id[k], ref.id[i]) << "slot " << k;
  EXPECT_EQ(p.x[k], ref.x[i]);
  EXPECT_EQ(p.v[k], ref.v[i]);
  EXPECT_EQ(p.w[k], ref.w[i]);
  EXPECT_EQ(p.f[k], ref.f[i]);
  EXPECT_EQ(p.t[k], ref.t[i]);
  EXPECT_EQ(p.r[k], ref.r[i]);
  EXPECT_EQ(p.m[k], ref.m[i]);
  EXPECT_EQ(p.inv_m[k], ref.inv_m[i]);
  EXPECT_EQ(p.inv_I[k], ref.inv_I[i]);
  EXPECT_EQ(p.material[k], ref.material[i]);
  EXPECT_EQ(p.mobility[k], ref.mobility[i]);
}

TEST(ParticleStore, PermuteMovesEveryArrayTogether) {
  ParticleStore p = three();
  p.permute({2, 0, 1});  // new slot k holds old particle order[k]
  ASSERT_EQ(p.size(), 3u);
  expect_particle(p, 0, 2);
  expect_particle(p, 1, 0);
  expect_particle(p, 2, 1);
}

TEST(ParticleStore, CompactKeepsTheMarkedInOrder) {
  ParticleStore p = three();
  p.compact({1, 0, 1});
  ASSERT_EQ(p.size(), 2u);
  expect_particle(p, 0, 0);
  expect_particle(p, 1, 2);
  EXPECT_EQ(p.id.size(), 2u);
  EXPECT_EQ(p.mobility.size(), 2u);
  EXPECT_EQ(p.inv_I.size(), 2u);
}

}  // namespace
