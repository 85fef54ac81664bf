// Analytic walls: planes (infinite, or a finite rectangle) and the inner
// surface of cylinders (moulds, shear boxes). Each translates with a velocity
// that stages and controllers may change during a run; the reaction force of
// the particles on it is recorded every step.
#pragma once
#include <limits>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace terron {

enum class WallShape { plane, cylinder };

struct WallGeometryHit {
  Vec3 n;        // unit normal from the particle centre toward the wall
  double delta;  // overlap [m]
  double arm;    // distance from the particle centre to the contact point [m]
};

struct Wall {
  std::string name;
  WallShape shape = WallShape::plane;
  Vec3 origin = Vec3::Zero();     // plane: a point on it; cylinder: centre of its base
  Vec3 normal = Vec3::UnitZ();    // plane: unit normal toward the particles; cylinder: unit axis
  Vec3 u_axis = Vec3::UnitX();    // finite plane: first in-plane direction
  double half_u = std::numeric_limits<double>::infinity();  // finite plane half extents [m]
  double half_v = std::numeric_limits<double>::infinity();
  double hole_radius = 0.0;       // plane: no contact within this distance of origin [m]
                                  // (the flanges of a split shear box)
  double radius = 0.0;            // cylinder [m]
  double length = std::numeric_limits<double>::infinity();  // cylinder, along the axis [m]
  std::uint16_t material = 0;
  bool active = true;

  Vec3 velocity = Vec3::Zero();   // [m/s]
  Vec3 force = Vec3::Zero();      // reaction of the particles on the wall this step [N]
  // Over its contacts this step, for the servos: the springs' k_n [N/m] and the
  // dashpots' eta_n [N s/m].
  double contact_stiffness = 0;
  double contact_damping = 0;
  Vec3 displacement_since_build = Vec3::Zero();

  // Contact candidates (particles within r + skin at the last build) and history.
  std::vector<Index> cand;
  std::vector<Vec3> shear;
  std::vector<std::uint8_t> flags;

  // Signed distance from x to the surface, positive on the particles' side.
  double distance(const Vec3& x) const;
  // Geometry of the contact with a sphere; delta <= 0 when not touching or
  // outside the wall's extent.
  WallGeometryHit hit(const Vec3& x, double r) const;
  // Area used to turn a force into a pressure (finite plane; cylinder: its cross section).
  double area() const;
};

}  // namespace terron
