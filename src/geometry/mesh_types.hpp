// Rigid triangle-mesh tools: the mesh container, its rigid pose, and two generators (box,
// subdivided rectangle) that tests, benchmarks and simple scenarios use instead of files.
//
// A tool mesh is stored once in its own body frame; when the tool moves only its RigidPose
// changes, so search structures and topology built on the body-frame mesh never rebuild.
#pragma once
#include <array>
#include <vector>

#include "core/types.hpp"

namespace terron {

struct Aabb {
  Vec3 min = Vec3::Constant(0.0);
  Vec3 max = Vec3::Constant(0.0);
};

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<Index, 3>> triangles;

  std::size_t num_triangles() const { return triangles.size(); }
  const Vec3& corner(std::size_t tri, int k) const { return vertices[triangles[tri][k]]; }
  double triangle_area(std::size_t tri) const;
  double area() const;
  // Over the referenced vertices only, so unused vertices left by a file do not inflate it.
  Aabb bounds() const;
};

// world = R * body + t. R is assumed orthonormal (a rotation), so its inverse is R^T.
struct RigidPose {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();

  Vec3 to_world(const Vec3& p_body) const { return R * p_body + t; }
  Vec3 to_body(const Vec3& p_world) const { return R.transpose() * (p_world - t); }
  Vec3 dir_to_world(const Vec3& d_body) const { return R * d_body; }
  Vec3 dir_to_body(const Vec3& d_world) const { return R.transpose() * d_world; }
};

// Closed axis-aligned box [lo, hi], 8 vertices, 12 triangles, outward (counter-clockwise seen
// from outside) orientation.
TriangleMesh make_box_mesh(const Vec3& lo, const Vec3& hi);

// Rectangle origin + s*u + t*v, s,t in [0,1], cut into nu x nv cells of 2 triangles each
// (2*nu*nv triangles, (nu+1)*(nv+1) shared vertices). Normal along u x v. Vertex (i, j) is
// computed as origin + (i/nu) u + (j/nv) v so that a coarse and a fine plate share exactly
// the same corner coordinates.
TriangleMesh make_plate_mesh(const Vec3& origin, const Vec3& u, const Vec3& v, int nu, int nv);

}  // namespace terron
