// Tool meshes in the World: a sphere resting on a plate of 2 triangles, on the same plate cut
// into 20,000 triangles and on the analytic plane feels the same force; one sliding and
// rolling across many edges keeps exactly one contact and the analytic plane's force every
// step (the tangential spring follows it from triangle to triangle); edge and vertex contacts
// on a box against hand-computed geometry; the force and torque on a moving tool equal minus
// what it puts on the particles, every step; the force profile bins each contact by its
// contact point's height; a rotating plate drags a sphere with the velocity omega x (p - p_ref)
// of its surface.
#include <gtest/gtest.h>

#include <cmath>

#include "world_fixtures.hpp"

using namespace terron;
using namespace terron::testing;

namespace {

constexpr double kR = 1.25e-3, kSkin = 2e-4, kHalf = 0.01;

// Square plate [-kHalf, kHalf]^2 at z = 0, normal +z, n x n cells (2 n^2 triangles).
std::shared_ptr<const ToolShape> plate(int n, MeshSearchKind kind = MeshSearchKind::kGrid) {
  const TriangleMesh m =
      make_plate_mesh(Vec3(-kHalf, -kHalf, 0), Vec3(2 * kHalf, 0, 0), Vec3(0, 2 * kHalf, 0), n, n);
  return make_tool_shape(m, kind, kR + kSkin);
}

// One sphere on a floor: the analytic plane (tool == nullptr) or a tool mesh, same material.
World sphere_world(std::shared_ptr<const ToolShape> tool, const Vec3& x, double beta,
                   double friction = 30.0, Vec3 g = Vec3(0, 0, -9.81)) {
  World w = world_with(soil(friction, beta), g, 2e-7, kSkin);
  if (tool)
    w.tools.push_back(make_tool("plate", tool, 0, Vec3::Zero()));
  else
    w.walls = {floor_plane()};
  w.p.add(0, x, kR, 2650.0, 0);
  w.prepare();
  return w;
}

double kn_wall(const World& w) { return w.wall_constants(0, 0).k_coef * M_PI * kR; }

// The box [0, kBoxEdge]^3 as a tool: crease edges and corners for hand geometry.
constexpr double kBoxEdge = 0.01;
std::shared_ptr<const ToolShape> box_tool() {
  return make_tool_shape(make_box_mesh(Vec3::Zero(), Vec3::Constant(kBoxEdge)),
                         MeshSearchKind::kGrid, kR + kSkin);
}

}  // namespace

TEST(ToolContact, RestingSphereFeelsTheSameForceOnCoarseFineAndAnalyticFloors) {
  const Vec3 x0(0.00123, 0.00077, kR);
  World plane = sphere_world(nullptr, x0, 0.5);
  World coarse = sphere_world(plate(1), x0, 0.5);
  World fine = sphere_world(plate(100), x0, 0.5);
  ASSERT_EQ(fine.tools[0].shape->mesh().num_triangles(), 20000u);
  for (int s = 0; s < 40000; ++s) {  // damped to rest (beta_n = 0.5), as RestingSphere
    plane.step();
    coarse.step();
    fine.step();
    ASSERT_LE(fine.tools[0].contacts, 1u) << "step " << s;
  }
  EXPECT_EQ(fine.tools[0].contacts, 1u);
  EXPECT_GT(fine.tools[0].cand_tris.size(), 4u) << "the sphere should overlap many triangles";
  const double weight = plane.p.m[0] * 9.81;
  EXPECT_NEAR(plane.walls[0].force.z(), -weight, 1e-6 * weight);
  for (const World* w : {&coarse, &fine}) {
    const Vec3 f = w->tools[0].force, ref = plane.walls[0].force;
    EXPECT_LE((f - ref).norm(), 1e-9 * ref.norm()) << f.transpose() << " vs " << ref.transpose();
    EXPECT_NEAR(w->p.x[0].z(), plane.p.x[0].z(), 1e-9 * kR);
  }
}

// Slides (then rolls, as friction spins it up) over the 20,000-triangle plate, once along a
// generic line and once exactly along the diagonal edges through the vertices.
TEST(ToolContact, SphereSlidingAcrossManyEdgesKeepsOneContactAndTheAnalyticForce) {
  for (const auto& [start, v0] : {std::pair{Vec3(-0.00623, -0.00471, 0), Vec3(0.8, 0.35, 0)},
                                  std::pair{Vec3(-0.004, -0.004, 0), Vec3(0.6, 0.6, 0)}}) {
    World probe = sphere_world(nullptr, Vec3(0, 0, kR), 0.3);
    const double settle = probe.p.m[0] * 9.81 / kn_wall(probe);  // equilibrium overlap
    Vec3 x0 = start;
    x0.z() = kR - settle;
    World plane = sphere_world(nullptr, x0, 0.3, 25.0);
    World fine = sphere_world(plate(100), x0, 0.3, 25.0);
    plane.p.v[0] = fine.p.v[0] = v0;
    double max_step_change = 0, max_tangential = 0;
    Vec3 last = Vec3::Zero();
    for (int s = 0; s < 30000; ++s) {
      plane.step();
      fine.step();
      ASSERT_EQ(fine.tools[0].contacts, 1u) << "step " << s;
      const Vec3 f = fine.tools[0].force, ref = plane.walls[0].force;
      ASSERT_LE((f - ref).norm(), 1e-9 * ref.norm()) << "step " << s;
      if (s > 0) max_step_change = std::max(max_step_change, (f - last).norm());
      max_tangential = std::max(max_tangential, std::hypot(f.x(), f.y()));
      last = f;
    }
    const double travelled = (fine.p.x[0] - x0).norm();
    EXPECT_GT(travelled, 10 * 2 * kHalf / 100) << "should cross more than 10 cells";
    EXPECT_GT(max_tangential, 0.1 * plane.p.m[0] * 9.81) << "friction never acted";
    // No jump: a lost spring would drop the tangential force to zero in one step.
    EXPECT_LT(max_step_change, 0.05 * max_tangential);
    EXPECT_GT(fine.p.w[0].norm(), 0.0);
  }
}

// A box [0, 10 mm]^3 (crease edges and corners), one fixed-in-place sphere per case; the
// first step's force is the law's k_n overlap along the hand-computed normal.
TEST(ToolContact, EdgeAndVertexContactsOnABoxMatchHandGeometry) {
  const double hi = kBoxEdge;
  const auto box = box_tool();
  struct Case {
    Vec3 centre, closest;
  };
  const Case cases[] = {
      {Vec3(hi + 6e-4, hi + 8e-4, 0.005), Vec3(hi, hi, 0.005)},   // edge along z
      {Vec3(0.004, -5e-4, hi + 7e-4), Vec3(0.004, 0, hi)},        // edge along x
      {Vec3(hi + 5e-4, hi + 4e-4, hi + 6e-4), Vec3(hi, hi, hi)},  // corner
      {Vec3(-4e-4, -6e-4, -5e-4), Vec3(0, 0, 0)},                 // opposite corner
      {Vec3(0.003, 0.006, hi + 9e-4), Vec3(0.003, 0.006, hi)},    // face, for comparison
  };
  for (const Case& c : cases) {
    World w = world_with(soil(30, 0.0), Vec3::Zero(), 1e-7, kSkin);
    w.tools.push_back(make_tool("box", box, 0, Vec3(0.005, 0.005, 0.005)));
    w.p.add(0, c.centre, kR, 2650.0, 0);
    w.prepare();
    w.step();
    const Vec3 d = c.centre - c.closest;
    const Vec3 expected = kn_wall(w) * (kR - d.norm()) * d.normalized();
    EXPECT_EQ(w.tools[0].contacts, 1u) << c.centre.transpose();
    EXPECT_LE((w.p.f[0] - expected).norm(), 1e-9 * expected.norm())
        << "got " << w.p.f[0].transpose() << " expected " << expected.transpose();
    EXPECT_LE((w.tools[0].force + expected).norm(), 1e-9 * expected.norm());
    // Torque on the tool about its reference point from the force at the contact point.
    const Vec3 torque = (c.closest - w.tools[0].reference).cross(-expected);
    EXPECT_LE((w.tools[0].torque - torque).norm(), 1e-9 * expected.norm() * 0.01);
  }
}

// The force profile (ToolForceProfile): five spheres pressed on a box [0, 10 mm]^3, bins of
// 2 mm up z from z = 1 mm: each contact's force lands in the bin of its contact point's height
// (hand geometry: the face, bottom and top contact points), one below the origin in the first
// bin and one beyond the last bin in the last; off (no bins) it stays empty.
TEST(ToolContact, ForceProfileBinsEachContactByTheHeightOfItsContactPoint) {
  const double hi = kBoxEdge;
  const auto box = box_tool();
  struct Case {
    Vec3 centre, closest;
    std::size_t bin;
  };
  const Case cases[] = {
      {Vec3(hi + 6e-4, 0.005, 0.0015), Vec3(hi, 0.005, 0.0015), 0},  // s = 0.25 bins
      {Vec3(hi + 7e-4, 0.005, 0.0042), Vec3(hi, 0.005, 0.0042), 1},  // s = 1.6
      {Vec3(hi + 8e-4, 0.005, 0.0087), Vec3(hi, 0.005, 0.0087), 3},  // s = 3.85
      {Vec3(0.005, 0.004, -7e-4), Vec3(0.005, 0.004, 0), 0},         // s = -0.5: first bin
      {Vec3(0.004, 0.005, hi + 9e-4), Vec3(0.004, 0.005, hi), 3},    // s = 4.5: last bin
  };
  World w = world_with(soil(30, 0.0), Vec3::Zero(), 1e-7, kSkin);
  w.tools.push_back(make_tool("box", box, 0, Vec3(0.005, 0.005, 0.005)));
  ToolForceProfile& prof = w.tools[0].profile;
  prof.origin = Vec3(0, 0, 0.001);
  prof.bin = 0.002;
  prof.force.assign(4, Vec3::Constant(99.0));  // stale values must be cleared each step
  std::uint32_t id = 0;
  for (const Case& c : cases) w.p.add(id++, c.centre, kR, 2650.0, 0);
  w.prepare();
  w.step();
  ASSERT_EQ(w.tools[0].contacts, 5u);
  std::vector<Vec3> expected(4, Vec3::Zero());
  for (const Case& c : cases) {
    const Vec3 d = c.centre - c.closest;
    expected[c.bin] -= kn_wall(w) * (kR - d.norm()) * d.normalized();  // on the tool
  }
  Vec3 sum = Vec3::Zero();
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_LE((prof.force[k] - expected[k]).norm(), 1e-9 * expected[0].norm()) << "bin " << k;
    sum += prof.force[k];
  }
  EXPECT_LE((sum - w.tools[0].force).norm(), 1e-12 * sum.norm());

  World off = world_with(soil(30, 0.0), Vec3::Zero(), 1e-7, kSkin);
  off.tools.push_back(make_tool("box", box, 0, Vec3(0.005, 0.005, 0.005)));
  off.p.add(0, cases[0].centre, kR, 2650.0, 0);
  off.prepare();
  off.step();
  EXPECT_EQ(off.tools[0].contacts, 1u);
  EXPECT_TRUE(off.tools[0].profile.force.empty());
}

// A tilted box moving (and turning) through a cloud of spheres, no gravity, no walls: every
// step the particles' total force and moment balance the tool's exactly (pair forces cancel
// in pairs). Grid and FCL searches give the same bits.
TEST(ToolContact, ForceAndTorqueOnTheToolBalanceTheParticlesEveryStep) {
  std::uint64_t hash[2] = {0, 0};
  for (int variant = 0; variant < 2; ++variant) {
    const MeshSearchKind kind = variant == 0 ? MeshSearchKind::kGrid : MeshSearchKind::kFcl;
    World w = world_with(soil(30, 0.3), Vec3::Zero(), 2e-7, kSkin);
    w.model.rolling = RollingModel::constant;
    w.materials[0].rolling_friction = 0.1;
    TriangleMesh box = make_box_mesh(Vec3(-0.004, -0.006, -0.003), Vec3(0.004, 0.006, 0.003));
    const Mat3 tilt = Eigen::AngleAxisd(0.4, Vec3(1, 2, 0.5).normalized()).toRotationMatrix();
    for (Vec3& v : box.vertices) v = tilt * v;
    w.tools.push_back(make_tool("block", make_tool_shape(box, kind, kR + kSkin), 0, Vec3::Zero()));
    ToolMotion m;
    m.velocity = Vec3(2.0, 0.3, 0);
    m.angular_velocity = Vec3(0, 0, 20.0);
    m.ramp_time = 2e-4;
    w.tools[0].set_motion(m, 0.0);
    Rng rng(3);
    std::uint32_t id = 0;
    for (int ix = 0; ix < 5; ++ix)
      for (int iy = 0; iy < 5; ++iy)
        for (int iz = 0; iz < 4; ++iz)
          w.p.add(id++, Vec3(0.0085 + ix * 2.6e-3, -0.0065 + iy * 2.6e-3, -0.004 + iz * 2.6e-3),
                  rng.uniform(1.0e-3, 1.25e-3), 2650.0, 0);
    w.prepare();
    std::size_t touching_steps = 0, most = 0;
    for (int s = 0; s < 12000; ++s) {
      w.step();
      Vec3 f = Vec3::Zero(), t = Vec3::Zero();
      double scale = 0.0;
      const Tool& tool = w.tools[0];
      for (std::size_t i = 0; i < w.p.size(); ++i) {
        f += w.p.f[i];
        t += (w.p.x[i] - tool.reference).cross(w.p.f[i]) + w.p.t[i];
        scale += w.p.f[i].norm();
      }
      ASSERT_LE((f + tool.force).norm(), 1e-12 * scale + 1e-300) << "step " << s;
      ASSERT_LE((t + tool.torque).norm(), 1e-12 * scale * 0.02 + 1e-300) << "step " << s;
      touching_steps += tool.contacts > 0;
      most = std::max(most, tool.contacts);
    }
    EXPECT_GT(touching_steps, 2500u);
    EXPECT_GE(most, 3u);
    hash[variant] = w.state_hash();
  }
  EXPECT_EQ(hash[0], hash[1]) << "grid and FCL candidate searches disagree";
}

// A plate turning about z through a reference point off its centre: the first step's
// tangential force on a sphere pressed onto it is -k_s v_rel dt with v_rel = -omega x (p - p_ref).
TEST(ToolContact, RotatingPlateDragsASphereWithItsSurfaceVelocity) {
  const Vec3 ref(-0.002, 0.003, 0.0), omega(0, 0, 3.0), x0(0.004, 0.001, kR - 2e-6);
  World w = world_with(soil(40, 0.0), Vec3::Zero(), 2e-7, kSkin);
  w.tools.push_back(make_tool("turntable", plate(1), 0, ref));
  ToolMotion m;
  m.angular_velocity = omega;
  w.tools[0].set_motion(m, 0.0);
  w.p.add(0, x0, kR, 2650.0, 0);
  w.prepare();
  w.step();
  const double kn = kn_wall(w), ks = w.wall_constants(0, 0).ks_ratio * kn;
  const Vec3 point(x0.x(), x0.y(), 0.0);
  const Vec3 v_rel = -omega.cross(point - ref);
  const Vec3 ft = -ks * v_rel * w.dt;
  const Vec3 expected = ft + Vec3(0, 0, kn * 2e-6);
  EXPECT_LE((w.p.f[0] - expected).norm(), 1e-9 * expected.norm())
      << w.p.f[0].transpose() << " vs " << expected.transpose();
  EXPECT_GT(ft.dot(omega.cross(point - ref)), 0.0) << "the plate drags the sphere along";
  // Next steps: the spring keeps growing along the surface's motion.
  const Vec3 f1 = w.p.f[0];
  w.step();
  const Vec3 f2 = w.p.f[0];
  EXPECT_NEAR(Vec3(f2 - f1).head<2>().norm(), ft.norm(), 1e-3 * ft.norm());
}
