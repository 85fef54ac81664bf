// Checks and repairs an imported tool mesh before it enters a simulation, and reports what it
// found in words a user can act on. This is the only file that includes CGAL (its
// Polygon_mesh_processing headers cost ~40 s per translation unit).
#pragma once
#include <string>

#include "geometry/mesh_types.hpp"

namespace terron {

struct MeshReport {
  std::size_t triangles_in = 0;
  std::size_t degenerate_removed = 0;  // repeated vertex index or (numerically) zero area
  std::size_t duplicates_removed = 0;  // same vertex set as an earlier triangle, any order
  std::size_t vertices_merged = 0;     // vertices at exactly the coordinates of an earlier one
  std::size_t unused_vertices_removed = 0;
  std::size_t flipped = 0;  // faces whose orientation was reversed
  // orient_polygon_soup had to split non-manifold vertices/edges to orient the surface.
  bool manifold = true;
  bool closed = false;
  std::size_t self_intersections = 0;  // intersecting triangle pairs (adjacent ones excluded)
  double area = 0.0;
  double volume = 0.0;  // NaN when the mesh is open
  Vec3 bbox_min = Vec3::Zero();
  Vec3 bbox_max = Vec3::Zero();

  std::string summary() const;
};

// Merges vertices with identical coordinates, removes degenerate and duplicate triangles and
// unused vertices, makes the orientation consistent (outward for closed components; for an
// open component, the orientation most of its input faces already had), and measures the
// result. Vertex indices are renumbered, triangle order is kept. Throws terron::Error if an
// index is out of range, a vertex is not finite, or no triangle is left.
MeshReport check_and_repair(TriangleMesh& mesh);

}  // namespace terron
