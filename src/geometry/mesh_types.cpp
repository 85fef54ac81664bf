// Triangle-mesh container helpers and the box / plate generators (see mesh_types.hpp).
#include "geometry/mesh_types.hpp"

#include <limits>

#include "core/error.hpp"

namespace terron {

double TriangleMesh::triangle_area(std::size_t tri) const {
  const Vec3& a = corner(tri, 0);
  return 0.5 * (corner(tri, 1) - a).cross(corner(tri, 2) - a).norm();
}

double TriangleMesh::area() const {
  double sum = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t) sum += triangle_area(t);
  return sum;
}

Aabb TriangleMesh::bounds() const {
  const double inf = std::numeric_limits<double>::infinity();
  Aabb box{Vec3::Constant(inf), Vec3::Constant(-inf)};
  for (const auto& tri : triangles) {
    for (Index v : tri) {
      box.min = box.min.cwiseMin(vertices[v]);
      box.max = box.max.cwiseMax(vertices[v]);
    }
  }
  if (triangles.empty()) box = Aabb{};
  return box;
}

TriangleMesh make_box_mesh(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m;
  // Vertex k has x from bit 0, y from bit 1, z from bit 2.
  for (int k = 0; k < 8; ++k) {
    m.vertices.emplace_back((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                            (k & 4) ? hi.z() : lo.z());
  }
  // Each quad listed counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

TriangleMesh make_plate_mesh(const Vec3& origin, const Vec3& u, const Vec3& v, int nu, int nv) {
  if (nu < 1 || nv < 1) {
    throw Error("make_plate_mesh: need at least 1 x 1 cells, got " + std::to_string(nu) + " x " +
                std::to_string(nv));
  }
  TriangleMesh m;
  m.vertices.reserve(static_cast<std::size_t>(nu + 1) * (nv + 1));
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i <= nu; ++i) {
      // Dividing (not multiplying by a precomputed 1/nu) keeps i == nu exactly at 1.0.
      m.vertices.push_back(origin + (double(i) / nu) * u + (double(j) / nv) * v);
    }
  }
  auto id = [nu](int i, int j) { return static_cast<Index>(j * (nu + 1) + i); };
  m.triangles.reserve(2 * static_cast<std::size_t>(nu) * nv);
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

}  // namespace terron
