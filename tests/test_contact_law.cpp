// The contact law against analytic results: static overlap, restitution and
// contact time of a linear spring-dashpot, the Coulomb slip threshold with
// micro-cohesion, objectivity of the tangential spring, and bond failure.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "contact/law.hpp"
#include "world_fixtures.hpp"

using namespace terron;
using namespace terron::testing;

TEST(HentzStiffness, CorrectedEquation3GivesPositiveFactor) {
  // docs/model.md: (1+2.65)/(0.65*1.28 + 1*(1-2.65*0.28)) = 3.349; eq. 5 ratio 0.2016.
  EXPECT_NEAR(hentz_normal_factor(0.28), 3.65 / (0.65 * 1.28 + (1 - 2.65 * 0.28)), 1e-15);
  EXPECT_NEAR(hentz_normal_factor(0.28), 3.349, 5e-4);
  EXPECT_NEAR(hentz_shear_ratio(0.28), 0.2016, 5e-5);
  EXPECT_LT(hentz_shear_ratio(0.38), 0.0);  // nu >= 1/alpha makes k_s negative
}

TEST(RestingSphere, OverlapIsWeightOverStiffness) {
  const double r = 1.25e-3;
  World w = world_with(soil(30, 0.5), Vec3(0, 0, -9.81), 2e-7);
  w.walls = {floor_plane()};
  w.p.add(0, Vec3(0, 0, r), r, 2650.0, 0);
  w.local_damping = 0.0;
  w.prepare();
  w.run_steps(40000);  // damped to rest (beta_n = 0.5)
  const double kn = w.wall_kn(0, w.walls[0]);
  EXPECT_NEAR(kn, 53.9e6 * hentz_normal_factor(0.28) * M_PI * r, 1e-9 * kn);
  const double expected = w.p.m[0] * 9.81 / kn;
  const double overlap = r - w.p.x[0].z();
  EXPECT_NEAR(overlap, expected, 1e-6 * expected);
  // The wall carries the weight.
  EXPECT_NEAR(w.walls[0].force.z(), -w.p.m[0] * 9.81, 1e-6 * w.p.m[0] * 9.81);
}

// Head-on collision of two equal spheres; linear spring-dashpot with damping
// ratio beta: e = exp(-beta pi / sqrt(1 - beta^2)), t_c = pi / (w0 sqrt(1 - beta^2)),
// w0 = sqrt(k_n / m_eff).
static void collide(double beta, double& restitution, double& contact_time, double& expected_e,
                    double& expected_tc) {
  const double r = 1e-3, v0 = 0.5;
  Material m = soil(30, beta);
  World w = world_with(m, Vec3::Zero(), 5e-9, 5e-5);
  w.p.add(0, Vec3(-r - 1e-6, 0, 0), r, 2650.0, 0);
  w.p.add(1, Vec3(r + 1e-6, 0, 0), r, 2650.0, 0);
  w.p.v[0] = Vec3(v0, 0, 0);
  w.p.v[1] = Vec3(-v0, 0, 0);
  w.reorder_on_build = false;
  w.prepare();
  const double kn = w.pair_kn(0, 1);
  const double meff = 0.5 * w.p.m[0];
  const double w0 = std::sqrt(kn / meff);
  expected_e = std::exp(-beta * M_PI / std::sqrt(1 - beta * beta));
  expected_tc = M_PI / (w0 * std::sqrt(1 - beta * beta));
  double t_start = -1, t_end = -1;
  for (int s = 0; s < 2000000 && t_end < 0; ++s) {
    w.step();
    const bool touching = w.contact_count() > 0;
    if (touching && t_start < 0) t_start = w.time - w.dt;
    if (!touching && t_start >= 0) t_end = w.time - w.dt;
  }
  contact_time = t_end - t_start;
  restitution = (w.p.v[1].x() - w.p.v[0].x()) / (2 * v0);
}

TEST(HeadOnCollision, RestitutionAndContactTimeMatchLinearSpringDashpot) {
  for (double beta : {0.0, 0.1, 0.3, 0.6}) {
    double e, tc, e_ref, tc_ref;
    collide(beta, e, tc, e_ref, tc_ref);
    // dt = 5e-9 s resolves the ~1.7e-5 s contact in ~3000 steps: the
    // start/end of contact are known to one step (0.1 % of t_c).
    EXPECT_NEAR(e, e_ref, 2e-3) << "beta = " << beta;
    EXPECT_NEAR(tc, tc_ref, 2e-3 * tc_ref) << "beta = " << beta;
  }
}

// One contact, driven by hand through the law: slides exactly at the cap.
TEST(TangentialSpring, SlidesExactlyAtMohrCoulombCapWithCohesion) {
  PairConstants pc;
  pc.k_coef = 0;
  pc.ks_ratio = 0.2;
  pc.tan_phi = std::tan(20.0 * M_PI / 180.0);
  pc.cohesion = 50e3;
  ContactInput in;
  in.n = Vec3::UnitZ();
  in.delta = 1e-6;
  in.kn = 1e5;
  in.m_eff = 1e-5;
  in.area = M_PI * 1e-6;
  in.spin_n = 0;
  in.w_rel.setZero();
  in.r_eff = 1e-3;
  const double dt = 1e-6, vt = 1e-3;  // slide i in +x relative to j
  in.vc = Vec3(vt, 0, 0);
  const double fn = in.kn * in.delta;
  const double cap = fn * pc.tan_phi + pc.cohesion * in.area;
  const double ks = pc.ks_ratio * in.kn;
  Vec3 shear = Vec3::Zero();
  std::uint8_t flags = kTouching;
  ContactOutput out;
  int steps_to_slip = -1;
  for (int s = 1; s < 100000; ++s) {
    evaluate_contact<DampingModel::none, TangentialModel::history, CohesionModel::contact,
                     RollingModel::none>(in, pc, dt, shear, flags, 0.0, out);
    const double ft = std::abs(out.force.x());
    if (ft < ks * vt * dt * s * (1 - 1e-12)) {
      steps_to_slip = s;
      break;
    }
    EXPECT_NEAR(out.force.x(), -ks * vt * dt * s, 1e-12 * ks * vt * dt * s);
  }
  // Elastic until |F_t| would pass the cap, then held exactly at the cap.
  EXPECT_EQ(steps_to_slip, int(std::ceil(cap / (ks * vt * dt))));
  EXPECT_NEAR(std::abs(out.force.x()), cap, 1e-12 * cap);
  EXPECT_NEAR(out.force.z(), -fn, 1e-15);
}

TEST(TangentialSpring, RigidRotationOfThePairRotatesForceAndKeepsMagnitude) {
  // Two touching spheres with a loaded spring spin as one rigid body about an
  // axis oblique to the normal: the spring must turn with them, unchanged in size.
  const double r = 1e-3;
  World w = world_with(soil(80, 0), Vec3::Zero(), 1e-7, 1e-4);
  w.reorder_on_build = false;
  const double d = 2 * r - 1e-6;
  w.p.add(0, Vec3(-d / 2, 0, 0), r, 2650, 0);
  w.p.add(1, Vec3(d / 2, 0, 0), r, 2650, 0);
  w.prepare();
  ASSERT_EQ(w.nl.size(), 1u);
  const Vec3 f0(0, 3e-3, -2e-3);
  w.nl.history.shear[0] = f0;
  w.nl.history.flags[0] = kTouching;
  const Vec3 omega = Vec3(0.3, 1.0, 2.0).normalized() * 50.0;  // rad/s
  // Rotate a quarter turn by prescribing rigid motion each step (forces off):
  // the law sees only the kinematics, so set velocities, advance, repeat.
  const double angle = 0.5 * M_PI;
  const int steps = int(angle / (omega.norm() * w.dt));
  w.dt = angle / (omega.norm() * steps);
  const Eigen::AngleAxisd step_rot(omega.norm() * w.dt, omega.normalized());
  for (int s = 0; s < steps; ++s) {
    for (int i = 0; i < 2; ++i) {
      w.p.v[i] = omega.cross(w.p.x[i]);
      w.p.w[i] = omega;
    }
    w.p.f[0].setZero();
    w.p.f[1].setZero();
    Vec3 shear = w.nl.history.shear[0];
    std::uint8_t flags = kTouching;
    ContactInput in;
    const Vec3 dx = w.p.x[1] - w.p.x[0];
    in.n = dx.normalized();
    in.delta = 2 * r - dx.norm();
    const double a = r - in.delta / 2;
    in.vc = w.p.v[0] - w.p.v[1] + (a * w.p.w[0] + a * w.p.w[1]).cross(in.n);
    in.spin_n = 0.5 * (w.p.w[0] + w.p.w[1]).dot(in.n);
    in.w_rel.setZero();
    in.kn = w.pair_kn(0, 1);
    in.m_eff = w.p.m[0] / 2;
    in.area = M_PI * r * r;
    in.r_eff = r / 2;
    ContactOutput out;
    evaluate_contact<DampingModel::none, TangentialModel::history, CohesionModel::none,
                     RollingModel::none>(in, w.pair_constants(0, 0), w.dt, shear, flags, 0.0, out);
    w.nl.history.shear[0] = shear;
    for (int i = 0; i < 2; ++i) w.p.x[i] = step_rot * w.p.x[i];
  }
  const Eigen::AngleAxisd total(angle, omega.normalized());
  const Vec3 expected = total * f0;
  const Vec3 got = w.nl.history.shear[0];
  // The exact relative velocity is zero only to first order in dt (the pair
  // moves along chords), so the shear is allowed a small drift.
  EXPECT_NEAR(got.norm(), f0.norm(), 1e-9 * f0.norm());
  EXPECT_LT((got - expected).norm(), 1e-3 * f0.norm());
}

TEST(Bond, BreaksAtTensileStrengthAndStaysBroken) {
  const double r = 1e-3;
  for (bool reform : {false, true}) {
    Material m = soil(30, 0);
    m.tensile_strength = 100e3;
    m.cohesion = 100e3;
    std::size_t bonds = 0;
    World w = bonded_pair(m, r, 2e-8, bonds, reform);
    ASSERT_EQ(bonds, 1u);
    // Pull the pair apart slowly at constant speed (fixed particles, moved by hand).
    const double kn = w.pair_kn(0, 1);
    const double strength = m.tensile_strength * M_PI * r * r;
    const double v = 1e-3;
    double peak = 0;
    bool broke = false;
    for (int s = 0; s < 200000 && !broke; ++s) {
      w.p.x[1].x() += v * w.dt;
      w.step();
      const double f = -w.p.f[1].x();  // tension holds particle 1 back
      peak = std::max(peak, f);
      broke = w.bond_count() == 0;
    }
    ASSERT_TRUE(broke);
    // Breaks within one step's stretch of the strength.
    EXPECT_NEAR(peak, strength, kn * v * w.dt * 1.01);
    EXPECT_LE(peak, strength);
    // Push back into contact: no bond unless re-forming was asked for.
    for (int s = 0; s < 20000; ++s) {
      w.p.x[1].x() -= 10 * v * w.dt;
      w.step();
    }
    ASSERT_GT(w.contact_count(), 0u);
    EXPECT_EQ(w.bond_count(), reform ? 1u : 0u);
  }
}
