// The softening bond (contact/law.hpp) against closed forms: a bond opened or
// slid monotonically dissipates its fracture energy lambda P^2 / (2 k) (P its
// strength, k the spring) and breaks at lambda P / k; unloaded part way it goes
// back along the elastic slope and reloads to the strength that is left; at
// lambda <= 1 it is the brittle bond to the last bit; and the World's kernel
// carries the damage (a pulled pair breaks at lambda times the brittle opening).
#include <gtest/gtest.h>

#include "contact/law.hpp"
#include "world_fixtures.hpp"

using namespace terron;
using namespace terron::testing;

namespace {

ContactOutput zero_output() {
  ContactOutput out;
  out.force.setZero();
  out.torque_i_per_arm.setZero();
  out.rolling_torque.setZero();
  out.fn_elastic = 0.0;
  return out;
}

constexpr auto kNoDamping = DampingModel::none;
constexpr auto kHistory = TangentialModel::history;
constexpr auto kBond = CohesionModel::bond;
constexpr auto kNoRolling = RollingModel::none;

// A bonded pair along x, its bond formed unloaded at zero overlap.
struct BondedPair {
  ContactInput in;
  PairConstants pc;
  Vec3 shear = Vec3::Zero();
  std::uint8_t flags = kTouching | kBonded;
  double delta0 = 0.0, damage = 0.0;
  BondedPair(double softening, double friction_tan) {
    in.n = Vec3(1, 0, 0);
    in.delta = 0.0;
    in.vc = Vec3::Zero();
    in.spin_n = 0.0;
    in.w_rel = Vec3::Zero();
    in.kn = 2.0e5;     // N/m
    in.m_eff = 1e-5;   // kg
    in.area = 3.0e-6;  // m^2
    in.r_eff = 5e-4;   // m
    pc.ks_ratio = 0.25;
    pc.tan_phi = friction_tan;
    pc.cohesion = 4.0e5;  // Pa: C = 1.2 N
    pc.tensile = 3.0e5;   // Pa: P = 0.9 N
    pc.softening = softening;
  }
  bool bonded() const { return flags & kBonded; }
  // One step of the law; returns its output.
  ContactOutput step(double dt) {
    ContactOutput out = zero_output();
    // When the pair does not interact the law leaves out as it was: zero.
    evaluate_contact<kNoDamping, kHistory, kBond, kNoRolling>(in, pc, dt, shear, flags, delta0, out,
                                                              {&delta0, &damage});
    return out;
  }
};

// Opens the pair by du a step until the bond breaks; returns the work done
// against the normal force (trapezoids) and the opening at the break.
void open_to_break(BondedPair& b, double du, double& work, double& opening, double& peak) {
  work = 0.0, peak = 0.0;
  double f_prev = 0.0;
  for (int s = 1; s < 10000000 && b.bonded(); ++s) {
    b.in.delta = -du * s;
    const double f = -b.step(1e-6).fn_elastic * (b.bonded() ? 1.0 : 0.0);  // tension > 0
    work += 0.5 * (f_prev + f) * du;
    peak = std::max(peak, f);
    f_prev = f;
    opening = du * s;
  }
}

}  // namespace

TEST(BondSoftening, TensionDissipatesLambdaTimesThePeakElasticEnergy) {
  for (double lambda : {2.0, 5.0, 20.0}) {
    BondedPair b(lambda, 0.0);
    const double P = b.pc.tensile * b.in.area, k = b.in.kn;
    const double u_peak = P / k;
    double work = 0, opening = 0, peak = 0;
    open_to_break(b, u_peak / 2000.0, work, opening, peak);
    EXPECT_FALSE(b.bonded());
    // Closed form: the triangle under (0,0)-(u_peak,P)-(lambda u_peak,0).
    EXPECT_NEAR(work, lambda * P * P / (2.0 * k), 1e-3 * lambda * P * P / (2.0 * k)) << lambda;
    EXPECT_NEAR(opening, lambda * u_peak, 2.0 * u_peak / 2000.0) << lambda;
    EXPECT_LE(peak, P * (1.0 + 1e-12));
    EXPECT_GT(peak, P * (1.0 - 1e-3));
  }
}

TEST(BondSoftening, TheWorkDoesNotDependOnTheStep) {
  // The return onto the softening line is consistent: coarse and fine steps dissipate
  // the same energy up to the corners at the peak and the break (O(step)).
  const double lambda = 8.0;
  double w_fine = 0, w_coarse = 0, o = 0, pk = 0;
  BondedPair fine(lambda, 0.0), coarse(lambda, 0.0);
  const double u_peak = fine.pc.tensile * fine.in.area / fine.in.kn;
  open_to_break(fine, u_peak / 4000.0, w_fine, o, pk);
  open_to_break(coarse, u_peak / 40.0, w_coarse, o, pk);
  EXPECT_NEAR(w_coarse, w_fine, 0.03 * w_fine);
}

TEST(BondSoftening, ShearDissipatesLambdaTimesThePeakElasticEnergy) {
  // Unloaded in the normal direction and frictionless: the cap is the bond's c A alone.
  const double lambda = 6.0, dt = 1e-6;
  BondedPair b(lambda, 0.0);
  const double C = b.pc.cohesion * b.in.area, ks = b.pc.ks_ratio * b.in.kn;
  const double s_peak = C / ks, ds = s_peak / 2000.0;
  b.in.vc = Vec3(0, ds / dt, 0);  // slide i along y relative to j
  double work = 0, f_prev = 0, slid = 0;
  for (int s = 1; s < 10000000 && b.bonded(); ++s) {
    const double f = b.bonded() ? std::abs(b.step(dt).force.y()) : 0.0;
    const double f_now = b.bonded() ? f : 0.0;
    work += 0.5 * (f_prev + f_now) * ds;
    f_prev = f_now;
    slid = ds * s;
  }
  EXPECT_FALSE(b.bonded());
  EXPECT_NEAR(work, lambda * C * C / (2.0 * ks), 1e-3 * lambda * C * C / (2.0 * ks));
  EXPECT_NEAR(slid, lambda * s_peak, 2.0 * ds);
}

TEST(BondSoftening, UnloadsElasticallyAndReloadsToTheStrengthLeft) {
  const double lambda = 10.0;
  BondedPair b(lambda, 0.0);
  const double P = b.pc.tensile * b.in.area, k = b.in.kn, u_peak = P / k;
  // Open to 4 u_peak: on the softening line, damage (4 - 1) / (lambda - 1) = 1/3.
  const int n = 4000;
  for (int s = 1; s <= n; ++s) {
    b.in.delta = -4.0 * u_peak * s / n;
    b.step(1e-6);
  }
  ASSERT_TRUE(b.bonded());
  const double damage = (4.0 - 1.0) / (lambda - 1.0);
  EXPECT_NEAR(b.damage, damage, 1e-12);
  // Close by u: the tension falls by k u, the damage stays.
  const double kept = b.damage;
  const double f_top = (1.0 - damage) * P;
  b.in.delta = -4.0 * u_peak + 0.5 * f_top / k;
  EXPECT_NEAR(-b.step(1e-6).fn_elastic, 0.5 * f_top, 1e-9 * P);
  EXPECT_EQ(b.damage, kept);
  // Reopen just short of where it left the softening line: elastic, below the cap.
  b.in.delta = -4.0 * u_peak + 1e-6 * u_peak;
  EXPECT_NEAR(-b.step(1e-6).fn_elastic, f_top - 1e-6 * P, 1e-9 * P);
  EXPECT_EQ(b.damage, kept);
  // Further: back on the line, softening again.
  b.in.delta = -5.0 * u_peak;
  EXPECT_NEAR(-b.step(1e-6).fn_elastic, (1.0 - 4.0 / (lambda - 1.0)) * P, 1e-9 * P);
}

TEST(BondSoftening, AtMostOneItIsTheBrittleBondBitForBit) {
  // The same path through a shear slip, a tensile break and friction afterwards, with the
  // yield state given (lambda 0 and 1) and without it: the same output bits, no damage.
  for (double lambda : {0.0, 1.0}) {
    BondedPair with(lambda, 0.4), without(lambda, 0.4);
    const double dt = 1e-6;
    for (int s = 1; s <= 3000; ++s) {
      const double delta = 2e-6 - 4e-9 * s;  // compressed, then pulled apart
      const Vec3 vc(0, 3e-3 * std::sin(1e-3 * s), 1e-3);
      with.in.delta = without.in.delta = delta;
      with.in.vc = without.in.vc = vc;
      ContactOutput a = zero_output(), b = zero_output();
      const bool la = evaluate_contact<kNoDamping, kHistory, kBond, kNoRolling>(
          with.in, with.pc, dt, with.shear, with.flags, with.delta0, a,
          {&with.delta0, &with.damage});
      const bool lb = evaluate_contact<kNoDamping, kHistory, kBond, kNoRolling>(
          without.in, without.pc, dt, without.shear, without.flags, without.delta0, b);
      ASSERT_EQ(la, lb) << s;
      if (!la) continue;
      ASSERT_EQ(a.force, b.force) << s;
      ASSERT_EQ(a.fn_elastic, b.fn_elastic) << s;
      ASSERT_EQ(with.shear, without.shear) << s;
      ASSERT_EQ(with.flags, without.flags) << s;
    }
    EXPECT_FALSE(with.bonded());
    EXPECT_EQ(with.damage, 0.0);
    EXPECT_EQ(with.delta0, 0.0);
  }
}

TEST(BondSoftening, TheWorldsKernelCarriesTheDamage) {
  // Two fixed spheres pulled apart by hand, as the brittle bond's test: with lambda 5
  // the bond holds to 5 times the brittle opening and the work is 5 P^2 / (2 k).
  const double r = 1e-3, lambda = 5.0;
  Material m = soil(30, 0);
  m.tensile_strength = 100e3;
  m.cohesion = 100e3;
  m.bond_softening = lambda;
  std::size_t bonds = 0;
  World w = bonded_pair(m, r, 2e-8, bonds);
  ASSERT_EQ(bonds, 1u);
  const double k = w.pair_kn(0, 1);
  const double P = m.tensile_strength * M_PI * r * r;
  const double v = 2e-3, du = v * w.dt;
  double work = 0, f_prev = 0, opening = 0, peak = 0;
  for (int s = 0; s < 2000000 && w.bond_count() > 0; ++s) {
    w.p.x[1].x() += du;
    w.step();
    const double f = w.bond_count() > 0 ? -w.p.f[1].x() : 0.0;
    work += 0.5 * (f_prev + f) * du;
    f_prev = f;
    peak = std::max(peak, f);
    opening = w.p.x[1].x() - w.p.x[0].x() - 2 * r;
  }
  ASSERT_EQ(w.bond_count(), 0u);
  EXPECT_NEAR(peak, P, 1e-3 * P);
  EXPECT_NEAR(opening, lambda * P / k, 3 * du);
  EXPECT_NEAR(work, lambda * P * P / (2 * k), 2e-3 * lambda * P * P / (2 * k));
}

TEST(BondSoftening, AtMostOneIsRefusedAsAMaterial) {
  // 0 < lambda <= 1 would read as softening and act as brittle: check_material (which every
  // file kind's reader calls) refuses it naming the key, the value and what is allowed.
  Material m = soil(30, 0);
  for (double ok : {0.0, 1.5, 40.0}) {
    m.bond_softening = ok;
    EXPECT_FALSE(check_material(m)) << ok;
  }
  for (double bad : {0.5, 1.0}) {
    m.bond_softening = bad;
    const MaterialProblem p = check_material(m);
    EXPECT_EQ(p.key, "bond_softening") << bad;
    EXPECT_NE(p.what.find("allowed: 0 (breaks at its peak) or lambda > 1"), std::string::npos)
        << p.what;
  }
  m.bond_softening = -1.0;  // below the registry's range: its own message
  EXPECT_EQ(check_material(m).key, "bond_softening");
}
