#include "geometry/walls.hpp"

#include <cmath>

namespace terron {

double Wall::distance(const Vec3& x) const {
  const Vec3 d = x - origin;
  if (shape == WallShape::plane) return d.dot(normal);
  const Vec3 radial = d - d.dot(normal) * normal;
  return radius - radial.norm();
}

WallGeometryHit Wall::hit(const Vec3& x, double r) const {
  WallGeometryHit h{Vec3::Zero(), -1.0, r};
  const Vec3 d = x - origin;
  if (shape == WallShape::plane) {
    const double s = d.dot(normal);
    // A particle more than a radius behind the plane has passed it; pushing it
    // back with a huge spring would blow up, so it is left alone (and the
    // stability checks catch tunnelling).
    if (s >= r || s <= -r) return h;
    if (hole_radius > 0.0 && (d - s * normal).squaredNorm() < hole_radius * hole_radius) return h;
    if (std::isfinite(half_u)) {
      const Vec3 v_axis = normal.cross(u_axis);
      if (std::abs(d.dot(u_axis)) > half_u || std::abs(d.dot(v_axis)) > half_v) return h;
    }
    h.n = -normal;
    h.delta = r - s;
    h.arm = s;
    return h;
  }
  const double axial = d.dot(normal);
  const Vec3 radial = d - axial * normal;
  const double rho = radial.norm();
  if (rho <= 0.0) return h;
  if (axial < 0.0 || axial > length) {
    // Beyond an end the sphere can still touch the rim (the circular edge):
    // without it a moving shear box would pass through grains straddling its
    // end and squeeze them without limit.
    const double end = axial < 0.0 ? 0.0 : length;
    const Vec3 rim = origin + end * normal + (radius / rho) * radial;
    const Vec3 to_rim = rim - x;
    const double dist = to_rim.norm();
    if (dist >= r || dist <= 0.0) return h;
    h.n = to_rim / dist;
    h.delta = r - dist;
    h.arm = dist;
    return h;
  }
  const double gap = radius - rho;
  if (gap >= r) return h;
  h.n = radial / rho;
  h.delta = r - gap;
  h.arm = gap;
  return h;
}

double Wall::area() const {
  if (shape == WallShape::cylinder) return M_PI * radius * radius;
  return 4.0 * half_u * half_v;
}

}  // namespace terron
