// Small worlds built in code for the physics tests.
#pragma once
#include <cmath>

#include "world/world.hpp"

namespace terron::testing {

inline Material soil(double friction_deg = 30.0, double beta = 0.0) {
  Material m;
  m.name = "soil";
  m.density = 2650.0;
  m.youngs_modulus = 53.9e6;
  m.poisson_ratio = 0.28;
  m.friction_angle_deg = friction_deg;
  m.damping_normal = beta;
  m.damping_tangential = beta;
  return m;
}

inline Wall floor_plane(double z = 0.0, std::uint16_t mat = 0) {
  Wall w;
  w.name = "floor";
  w.shape = WallShape::plane;
  w.origin = Vec3(0, 0, z);
  w.normal = Vec3::UnitZ();
  w.material = mat;
  return w;
}

// A plane at height z facing down, wall 1 above floor_plane() (wall 0), and a
// servo that presses it with `force` [N]: the servo-driven lid of the tests.
inline void add_floor_and_servo_lid(World& w, double z, double force) {
  Wall lid = floor_plane(z);
  lid.name = "lid";
  lid.normal = -Vec3::UnitZ();
  w.walls = {floor_plane(), lid};
  Servo s;
  s.wall = 1;
  s.target_force = force;
  w.servos = {s};
}

inline World world_with(const Material& m, Vec3 gravity, double dt, double skin = 2e-4) {
  World w;
  w.materials = {m};
  w.gravity = gravity;
  w.dt = dt;
  w.nl.skin = skin;
  return w;
}

// Two touching spheres of radius r on the x axis, bonded (m needs a tensile strength) and
// both fixed, for tests that pull them apart by hand; form_bonds()'s count in bonds.
inline World bonded_pair(const Material& m, double r, double dt, std::size_t& bonds,
                         bool reform = false) {
  World w = world_with(m, Vec3::Zero(), dt, 2e-4);
  w.model.cohesion = CohesionModel::bond;
  w.model.bond_reform = reform;
  w.reorder_on_build = false;
  w.p.add(0, Vec3(-r, 0, 0), r, 2650, 0);
  w.p.add(1, Vec3(r, 0, 0), r, 2650, 0);
  w.prepare();
  bonds = w.form_bonds();
  w.p.set_mobility(0, Mobility::fixed);
  w.p.set_mobility(1, Mobility::fixed);
  return w;
}

// Critical time step of one sphere on a wall spring: 2 sqrt(m/k).
inline double single_contact_period(double m, double k) { return 2.0 * M_PI * std::sqrt(m / k); }

}  // namespace terron::testing
