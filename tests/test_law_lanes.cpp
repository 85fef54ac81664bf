// The contact law on four or eight lanes (contact/law_batch.hpp) against the scalar law
// (contact/law.hpp), its independent reference: on random contacts drawn so
// that every branch of the scalar law is taken (bonds torn in tension, bonds
// broken in shear with and without overlap, sliding, sticking, springs with
// no history, lanes left out), each lane must give the scalar law's very bits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "contact/law.hpp"
#include "contact/law_batch.hpp"
#include "core/rng.hpp"

using namespace terron;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec3& a, double x, double y, double z) {
  return same_bits(a.x(), x) && same_bits(a.y(), y) && same_bits(a.z(), z);
}

struct Case {
  ContactInput in;
  PairConstants pc;
  Vec3 shear;
  std::uint8_t flags;
  double delta0;
};

// Magnitudes of a 1 mm grain pair: k_n ~ 1e5 N/m, overlaps ~ 1e-6 m, so forces
// ~ 0.1 N, with strengths drawn on both sides of them.
Case random_case(Rng& rng) {
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * rng.uniform(); };
  auto vec = [&](double s) { return Vec3(u(-s, s), u(-s, s), u(-s, s)); };
  Case c;
  c.in.n = vec(1).normalized();
  c.in.delta = u(-2e-6, 4e-6);  // about a third not touching
  c.in.vc = vec(0.05);
  c.in.spin_n = u(-50, 50);
  c.in.w_rel = vec(10);
  c.in.kn = u(0.5e5, 2e5);
  c.in.m_eff = u(1e-6, 1e-5);
  c.in.area = u(1e-6, 3e-6);
  c.in.r_eff = 5e-4;
  c.pc.ks_ratio = u(0.2, 0.8);
  c.pc.beta_n = u(0, 0.5);
  c.pc.beta_s = u(0, 0.5);
  c.pc.tan_phi = u(0, 0.8);
  c.pc.cohesion = u(0, 1e5);
  c.pc.tensile = u(0, 1e5);
  const double kind = rng.uniform();  // no spring, a small one, one beyond the cap
  c.shear = kind < 0.2 ? Vec3::Zero() : vec(kind < 0.6 ? 0.02 : 0.5);
  c.flags =
      std::uint8_t((rng.uniform() < 0.5 ? kBonded : 0) | (rng.uniform() < 0.7 ? kTouching : 0));
  c.delta0 = u(-2e-6, 4e-6);
  return c;
}

struct BranchCounts {
  int live = 0, dead = 0, torn = 0, sheared = 0;
};

template <DampingModel D, CohesionModel C>
void compare_lanes_with_scalar(std::uint64_t seed, BranchCounts& seen) {
  const double dt = 2e-7;
  Rng rng(seed);
  for (int batch = 0; batch < 5000; ++batch) {
    Case c[kLanes];
    ContactLanes in;
    HistoryLanes h;
    for (int l = 0; l < kLanes; ++l) {
      c[l] = random_case(rng);
      const ContactInput& s = c[l].in;
      in.n.x[l] = s.n.x(), in.n.y[l] = s.n.y(), in.n.z[l] = s.n.z();
      in.vc.x[l] = s.vc.x(), in.vc.y[l] = s.vc.y(), in.vc.z[l] = s.vc.z();
      in.delta[l] = s.delta, in.spin_n[l] = s.spin_n, in.kn[l] = s.kn, in.m_eff[l] = s.m_eff;
      in.area[l] = s.area;
      const PairConstants& pc = c[l].pc;
      in.ks_ratio[l] = pc.ks_ratio, in.beta_n[l] = pc.beta_n, in.beta_s[l] = pc.beta_s;
      in.tan_phi[l] = pc.tan_phi, in.cohesion[l] = pc.cohesion, in.tensile[l] = pc.tensile;
      h.shear.x[l] = c[l].shear.x(), h.shear.y[l] = c[l].shear.y(), h.shear.z[l] = c[l].shear.z();
      h.delta0[l] = c[l].delta0;
      h.bonded[l] = (c[l].flags & kBonded) ? -1 : 0;
    }
    // Every fourth batch leaves its last lane out: it must not interact.
    LaneMask present = LaneMask{} - 1;  // every lane
    if (batch % 4 == 3) present[kLanes - 1] = 0;
    const OutputLanes out = evaluate_contact_lanes<D, C>(in, dt, present, h);
    for (int l = 0; l < kLanes; ++l) {
      if (!present[l]) {
        EXPECT_FALSE(out.interacting[l]);
        continue;
      }
      Vec3 shear = c[l].shear;
      std::uint8_t flags = c[l].flags;
      ContactOutput ref;
      ref.force = ref.torque_i_per_arm = ref.rolling_torque = Vec3::Zero();
      ref.fn_elastic = 0.0;
      const bool live = evaluate_contact<D, TangentialModel::history, C, RollingModel::none>(
          c[l].in, c[l].pc, dt, shear, flags, c[l].delta0, ref);
      ASSERT_EQ(live, bool(out.interacting[l])) << "batch " << batch << " lane " << l;
      const bool was_bonded = C == CohesionModel::bond && (c[l].flags & kBonded);
      const bool still_bonded = C == CohesionModel::bond && (flags & kBonded);
      if (was_bonded && !still_bonded) {
        const bool tension =
            -c[l].in.kn * (c[l].in.delta - c[l].delta0) > c[l].pc.tensile * c[l].in.area;
        ++(tension ? seen.torn : seen.sheared);
      }
      if (!live) {
        ++seen.dead;
        continue;
      }
      ++seen.live;
      ASSERT_EQ(still_bonded, bool(h.bonded[l])) << "batch " << batch << " lane " << l;
      ASSERT_TRUE(same_bits(ref.force, out.force.x[l], out.force.y[l], out.force.z[l]))
          << "batch " << batch << " lane " << l;
      ASSERT_TRUE(same_bits(ref.torque_i_per_arm, out.torque_i_per_arm.x[l],
                            out.torque_i_per_arm.y[l], out.torque_i_per_arm.z[l]));
      ASSERT_TRUE(same_bits(ref.fn_elastic, out.fn_elastic[l]));
      ASSERT_TRUE(same_bits(shear, h.shear.x[l], h.shear.y[l], h.shear.z[l]));
    }
  }
}

}  // namespace

TEST(LaneLaw, SameBitsAsTheScalarLawOnEveryBranch) {
  BranchCounts none, contact, bond;
  compare_lanes_with_scalar<DampingModel::viscous, CohesionModel::none>(1, none);
  compare_lanes_with_scalar<DampingModel::none, CohesionModel::none>(2, none);
  compare_lanes_with_scalar<DampingModel::viscous, CohesionModel::contact>(3, contact);
  compare_lanes_with_scalar<DampingModel::none, CohesionModel::contact>(4, contact);
  compare_lanes_with_scalar<DampingModel::viscous, CohesionModel::bond>(5, bond);
  compare_lanes_with_scalar<DampingModel::none, CohesionModel::bond>(6, bond);
  // The draws reach every branch: contacts lost, bonds torn and sheared off.
  for (const BranchCounts* s : {&none, &contact, &bond}) {
    EXPECT_GT(s->live, 10000);
    EXPECT_GT(s->dead, 1000);
  }
  EXPECT_GT(bond.torn, 500);
  EXPECT_GT(bond.sheared, 500);
}

TEST(LaneLaw, SlidesAtTheCoulombCapLikeTheScalarLaw) {
  // A spring twice the cap: both laws cut it back to the cap, exactly alike.
  ContactInput s;
  s.n = Vec3(0, 0, 1);
  s.delta = 1e-6;
  s.vc = Vec3(0.01, 0, 0);
  s.spin_n = 0, s.kn = 1e5, s.m_eff = 1e-6, s.area = 1e-6, s.r_eff = 5e-4;
  s.w_rel.setZero();
  PairConstants pc;
  pc.ks_ratio = 0.5, pc.tan_phi = 0.5;
  const double cap = s.kn * s.delta * pc.tan_phi;
  Vec3 shear(-2 * cap, 0, 0);
  std::uint8_t flags = kTouching;
  ContactOutput ref;
  ASSERT_TRUE((evaluate_contact<DampingModel::none, TangentialModel::history, CohesionModel::none,
                                RollingModel::none>(s, pc, 1e-7, shear, flags, 0.0, ref)));
  EXPECT_NEAR(std::hypot(ref.force.x(), ref.force.y()), cap, 1e-15);  // the tangential part
  ContactLanes in{};
  HistoryLanes h{};
  for (int l = 0; l < kLanes; ++l) {
    in.n.z[l] = 1, in.delta[l] = s.delta, in.vc.x[l] = s.vc.x(), in.kn[l] = s.kn;
    in.m_eff[l] = s.m_eff, in.area[l] = s.area, in.ks_ratio[l] = pc.ks_ratio;
    in.tan_phi[l] = pc.tan_phi, h.shear.x[l] = -2 * cap;
  }
  const OutputLanes out = evaluate_contact_lanes<DampingModel::none, CohesionModel::none>(
      in, 1e-7, LaneMask{} - 1, h);
  for (int l = 0; l < kLanes; ++l) {
    EXPECT_TRUE(same_bits(ref.force, out.force.x[l], out.force.y[l], out.force.z[l]));
    EXPECT_TRUE(same_bits(shear, h.shear.x[l], h.shear.y[l], h.shear.z[l]));
  }
}

// The width this file was built for: eight lanes with AVX-512, four without (the
// test_law_lanes_four build of tests/CMakeLists.txt), so that both are exercised.
TEST(LaneLaw, WidthFollowsTheTargetsVectors) {
#if defined(__AVX512F__)
  EXPECT_EQ(kLanes, 8);
#else
  EXPECT_EQ(kLanes, 4);
#endif
  EXPECT_EQ(sizeof(Lanes), kLanes * sizeof(double));
}

// The transpose that gathers particle records into lanes (world/pair_kernels.hpp),
// against its definition element by element, at the width of this build: every
// element moves from (row, column) to (column, row) and keeps its bits, signed
// zero and NaN payload included.
TEST(LaneLaw, TransposeMovesEveryElementToTheMirroredPlace) {
  Lanes rows[kLanes];
  auto value = [](int r, int c) { return r == c && r == 1 ? -0.0 : 100.0 * r + c + 0.25; };
  for (int r = 0; r < kLanes; ++r)
    for (int c = 0; c < kLanes; ++c) rows[r][c] = value(r, c);
  rows[0][kLanes - 1] = std::nan("7");
  transpose_lanes(rows);
  for (int r = 0; r < kLanes; ++r)
    for (int c = 0; c < kLanes; ++c) {
      const double want = (c == 0 && r == kLanes - 1) ? std::nan("7") : value(c, r);
      EXPECT_EQ(std::memcmp(&rows[r][c], &want, sizeof want), 0) << "row " << r << " column " << c;
    }
}
