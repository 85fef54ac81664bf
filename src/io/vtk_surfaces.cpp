#include "io/vtk_surfaces.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <utility>

#include "core/error.hpp"

namespace terron {
namespace {

bool positive(double x) { return std::isfinite(x) && x > 0.0; }

std::string vec_str(const Vec3& v) {
  return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) +
         ")";
}

}  // namespace

SurfaceFrame plane_surface(std::string name, const Vec3& point, const Vec3& normal,
                           const Vec3& in_plane_u, double half_u, double half_v) {
  const double nn = normal.norm();
  if (!positive(nn)) throw Error("plane surface '" + name + "': normal must be non-zero");
  const Vec3 n = normal / nn;
  const Vec3 u_in_plane = in_plane_u - in_plane_u.dot(n) * n;
  // A u nearly along the normal would leave a direction dominated by rounding.
  if (!(u_in_plane.norm() > 1e-9 * in_plane_u.norm())) {
    throw Error("plane surface '" + name + "': in-plane direction " + vec_str(in_plane_u) +
                " is parallel to the normal " + vec_str(normal));
  }
  if (!positive(half_u) || !positive(half_v)) {
    throw Error("plane surface '" + name + "': half sizes must be > 0, got " +
                std::to_string(half_u) + " and " + std::to_string(half_v));
  }
  const Vec3 u = u_in_plane.normalized();
  const Vec3 v = n.cross(u);  // u x v = n, so counter-clockwise (u, v) faces along n
  SurfaceFrame s;
  s.name = std::move(name);
  s.vertices = {point - half_u * u - half_v * v, point + half_u * u - half_v * v,
                point + half_u * u + half_v * v, point - half_u * u + half_v * v};
  s.triangles = {{0, 1, 2}, {0, 2, 3}};
  return s;
}

SurfaceFrame cylinder_surface(std::string name, const Vec3& base_centre, const Vec3& axis_unit,
                              double radius, double length, int segments) {
  const double an = axis_unit.norm();
  if (!positive(an)) throw Error("cylinder surface '" + name + "': axis must be non-zero");
  if (!positive(radius) || !positive(length)) {
    throw Error("cylinder surface '" + name + "': radius and length must be > 0, got " +
                std::to_string(radius) + " and " + std::to_string(length));
  }
  if (segments < 3) {
    throw Error("cylinder surface '" + name + "': needs at least 3 segments, got " +
                std::to_string(segments));
  }
  const Vec3 a = axis_unit / an;
  const Vec3 e1 = a.unitOrthogonal();
  const Vec3 e2 = a.cross(e1);  // (e1, e2, a) right-handed, so the winding below faces outwards
  const double two_pi = 2.0 * std::acos(-1.0);
  SurfaceFrame s;
  s.name = std::move(name);
  s.vertices.resize(2 * static_cast<std::size_t>(segments));
  for (int i = 0; i < segments; ++i) {
    const double theta = two_pi * i / segments;
    const Vec3 radial = radius * (std::cos(theta) * e1 + std::sin(theta) * e2);
    s.vertices[i] = base_centre + radial;
    s.vertices[i + segments] = base_centre + length * a + radial;
  }
  s.triangles.reserve(2 * static_cast<std::size_t>(segments));
  for (Index i = 0; i < segments; ++i) {
    const Index j = (i + 1) % segments;
    s.triangles.push_back({i, j, j + segments});
    s.triangles.push_back({i, j + segments, i + segments});
  }
  return s;
}

SurfaceFrame triangle_mesh_surface(std::string name, const std::vector<Vec3>& vertices,
                                   const std::vector<std::array<Index, 3>>& triangles) {
  const auto nv = static_cast<long long>(vertices.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (Index i : triangles[t]) {
      if (i < 0 || i >= nv) {
        throw Error("mesh surface '" + name + "': triangle " + std::to_string(t) +
                    " refers to vertex " + std::to_string(i) + " but there are " +
                    std::to_string(nv) + " vertices");
      }
    }
  }
  SurfaceFrame s;
  s.name = std::move(name);
  s.vertices = vertices;
  s.triangles = triangles;
  return s;
}

}  // namespace terron
