// Hard cases: each runs stably or is refused/stopped with a reason that names
// the particle and the step; none produces NaN silently.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "core/error.hpp"
#include "world_fixtures.hpp"

using namespace terron;
using namespace terron::testing;

static World box_bed(double rmin, double rmax, int count, double beta = 0.3) {
  World w = world_with(soil(30, beta), Vec3(0, 0, -9.81), 1.0, 0.4 * rmin);
  Rng rng(5);
  const double a = 2.05 * rmax;
  const int side = 8;
  for (int k = 0; int(w.p.size()) < count; ++k)
    for (int j = 0; j < side && int(w.p.size()) < count; ++j)
      for (int i = 0; i < side && int(w.p.size()) < count; ++i)
        w.p.add(std::uint32_t(w.p.size()), Vec3(i + 0.5, j + 0.5, k + 0.5) * a,
                rng.uniform(rmin, rmax), 2650, 0);
  const double L = side * a;
  w.walls.push_back(floor_plane());
  for (int c = 0; c < 2; ++c) {
    Wall lo = floor_plane(), hi = floor_plane();
    lo.normal = Vec3::Unit(c);
    hi.normal = -Vec3::Unit(c);
    hi.origin = Vec3::Unit(c) * L;
    w.walls.push_back(lo);
    w.walls.push_back(hi);
  }
  w.prepare();
  w.dt = 0.2 * w.critical_time_step();
  return w;
}

static double max_relative_overlap(const World& w) {
  double worst = 0;
  for (std::size_t k = 0; k < w.nl.size(); ++k) {
    const Index i = w.nl.pi[k], j = w.nl.pj[k];
    const double d = (w.p.x[j] - w.p.x[i]).norm();
    worst = std::max(worst, (w.p.r[i] + w.p.r[j] - d) / std::min(w.p.r[i], w.p.r[j]));
  }
  return worst;
}

static bool all_finite(const World& w) {
  for (std::size_t i = 0; i < w.p.size(); ++i)
    if (!w.p.x[i].allFinite() || !w.p.v[i].allFinite()) return false;
  return true;
}

TEST(Stability, RadiusRatioFiveSettlesWithoutBlowingUp) {
  World w = box_bed(0.4e-3, 2.0e-3, 300);
  w.local_damping = 0.2;
  const double e0 = w.energy().total();
  w.run_steps(20000);
  ASSERT_TRUE(all_finite(w));
  EXPECT_LT(max_relative_overlap(w), 0.05);
  EXPECT_LT(w.energy().total(), e0);                  // damped: energy only goes down
  for (const auto& x : w.p.x) EXPECT_GT(x.z(), 0.0);  // none fell through the floor
}

TEST(Stability, FastParticleOntoBedStaysAboveTheFloor) {
  World w = box_bed(1.0e-3, 1.5e-3, 256);
  w.local_damping = 0.3;
  w.run_steps(15000);  // a settled-ish bed
  // A projectile at 20 m/s: its overlap at impact is v sqrt(m_eff/k) ~ 0.1 r.
  const double top = [&] {
    double z = 0;
    for (const auto& x : w.p.x) z = std::max(z, x.z());
    return z;
  }();
  w.p.add(9999, Vec3(0.012, 0.012, top + 6e-3), 1.2e-3, 2650, 0);
  w.p.v.back() = Vec3(0, 0, -20.0);
  w.local_damping = 0.0;
  w.rebuild_neighbours();
  double worst = 0;
  for (int s = 0; s < 6000; ++s) {
    w.step();
    worst = std::max(worst, max_relative_overlap(w));
  }
  ASSERT_TRUE(all_finite(w));
  EXPECT_LT(worst, 0.5);
  for (std::size_t i = 0; i < w.p.size(); ++i) EXPECT_GT(w.p.x[i].z(), 0.0) << w.p.id[i];
}

// What a run of the 256-grain bed at `fraction` of the critical time step did:
// stopped by the instability check, or how far it strayed from what a stable,
// damped run does (finite state, small overlaps, energy that only goes down).
struct RunOutcome {
  std::string stopped;       // the InstabilityError's message, "" when it ran to the end
  bool finite = true;        // every position and velocity finite at the end
  double worst_overlap = 0;  // largest relative overlap seen (sampled every 10 steps)
  double energy_gain = 0;    // largest rise of the total energy over its start, J
  double energy_scale = 0;   // the start's total energy, J
  int steps = 0;
};

static RunOutcome run_bed_at(double fraction, int steps) {
  World w = box_bed(1.0e-3, 1.5e-3, 256);
  w.dt = fraction * w.critical_time_step();
  RunOutcome o;
  const double e0 = w.energy().total();
  o.energy_scale = e0;
  try {
    for (; o.steps < steps; ++o.steps) {
      w.step();
      if (o.steps % 10 == 0) {
        o.worst_overlap = std::max(o.worst_overlap, max_relative_overlap(w));
        o.energy_gain = std::max(o.energy_gain, w.energy().total() - e0);
      }
    }
  } catch (const InstabilityError& e) {
    o.stopped = e.what();
  }
  o.finite = all_finite(w);
  return o;
}

// A damped bed settling between fixed walls has no energy source: its total
// energy (kinetic + elastic + gravity) can only fall. Measured at 0.9 of the
// critical step: rises of 1e-8 of it (round-off), overlaps of 0.15 %.
static constexpr double kEnergyRiseTolerance = 1e-4;  // of the starting energy
static constexpr double kOverlapTolerance = 0.05;     // of the smaller radius

static std::string describe(const RunOutcome& o) {
  std::ostringstream os;
  os << o.steps << " steps; stopped: '" << o.stopped << "'; finite: " << o.finite
     << "; worst overlap " << o.worst_overlap << "; energy rise " << o.energy_gain << " J of "
     << o.energy_scale << " J";
  return os.str();
}

static bool ran_stably(const RunOutcome& o) {
  return o.stopped.empty() && o.finite && o.worst_overlap < kOverlapTolerance &&
         o.energy_gain < kEnergyRiseTolerance * o.energy_scale;
}

// Below the critical step velocity Verlet is stable: the run must go to the
// end with no stop, finite, barely overlapping, and never gaining energy.
TEST(Stability, TimeStepAtNineTenthsOfCriticalRunsStably) {
  const RunOutcome o = run_bed_at(0.9, 20000);
  EXPECT_EQ(o.stopped, "");
  EXPECT_TRUE(o.finite);
  EXPECT_LT(o.worst_overlap, kOverlapTolerance);
  EXPECT_LT(o.energy_gain, kEnergyRiseTolerance * o.energy_scale);
  EXPECT_TRUE(ran_stably(o)) << describe(o);
}

// The control for the test above: the same bed and checks at three times the
// critical step must be judged unstable, so those checks can fail. Both the
// run's own stop and, independently, the energy bound catch it.
TEST(Stability, ThreeTimesCriticalIsNotMistakenForStable) {
  const RunOutcome o = run_bed_at(3.0, 20000);
  EXPECT_FALSE(ran_stably(o)) << describe(o);
  EXPECT_NE(o.stopped, "") << describe(o);
  EXPECT_GT(o.energy_gain, kEnergyRiseTolerance * o.energy_scale) << describe(o);
}

TEST(Stability, TimeStepAboveTheLimitStopsNamingParticleAndStep) {
  // Bypass the scenario check on purpose: three times the critical step must
  // be caught by the run itself, before any NaN reaches the output.
  World w = box_bed(1.0e-3, 1.5e-3, 256, 0.0);
  w.dt = 3.0 * w.critical_time_step();
  std::string msg;
  try {
    w.run_steps(200000);
  } catch (const InstabilityError& e) {
    msg = e.what();
  }
  ASSERT_FALSE(msg.empty()) << "the blow-up was not detected";
  EXPECT_NE(msg.find("unstable at step "), std::string::npos) << msg;
  EXPECT_NE(msg.find("particle"), std::string::npos) << msg;
  EXPECT_TRUE(all_finite(w)) << "NaN reached the state before the stop";
}

TEST(Stability, HundredTimesStifferRunsAtItsOwnTimeStep) {
  World w = box_bed(1.0e-3, 1.5e-3, 256);
  const double dt_soft = w.dt;
  w.materials[0].youngs_modulus *= 100;
  w.prepare();
  w.dt = 0.2 * w.critical_time_step();
  EXPECT_NEAR(w.dt, dt_soft / 10, 1e-9 * dt_soft);
  w.local_damping = 0.2;
  w.run_steps(20000);
  ASSERT_TRUE(all_finite(w));
  EXPECT_LT(max_relative_overlap(w), 0.01);
}

// A servo-driven lid on a damped grain, at a time step small against the
// grain's period (as on a lab platen, where the smallest grain sets it): the
// dashpot then answers a change of the lid's speed 10x more strongly than the
// spring answers its move. The reference is statics: at rest, the lid carries
// exactly the target force.
TEST(Stability, ServoOnADampedGrainSettlesOnItsTargetInsteadOfOscillating) {
  World w = world_with(soil(30, 0.3), Vec3::Zero(), 1.0, 2e-4);
  w.p.add(0, Vec3(0, 0, 1e-3), 1e-3, 2650, 0);
  add_floor_and_servo_lid(w, 2.05e-3, 0.5);  // N: an overlap of ~2 % of the radius each side
  Servo& s = w.servos[0];
  s.gain = 0.3, s.integral_gain = 1e-4, s.max_speed = 0.5;  // the direct shear's
  w.prepare();
  w.dt = 0.04 * w.critical_time_step();
  const double eta_over_k_dt = 2 * 0.3 * std::sqrt(w.p.m[0] / w.wall_kn(0, w.walls[1])) / w.dt;
  ASSERT_GT(eta_over_k_dt, 8.0) << "the case must have the dashpot dominate a step";
  w.run_steps(20000);
  double f = 0, v_max = 0;
  for (int k = 0; k < 200; ++k) {
    w.step();
    f += w.walls[1].force.z() / 200;
    v_max = std::max(v_max, std::abs(w.walls[1].velocity.z()));
  }
  EXPECT_NEAR(f, 0.5, 0.005) << "mean lid force over the last 200 steps [N]";
  EXPECT_LT(v_max, 1e-3 * s.max_speed) << "the lid still moves: the servo oscillates";
}
