// Loading tool meshes (STL ASCII/binary, OBJ, PLY) through assimp into a welded TriangleMesh,
// with the unit scale and placement the scenario asks for.
//
// Welding matters: the contact code finds edge and vertex neighbours through shared vertex
// indices, and the closed/volume check needs them too. STL stores a normal per facet, which
// assimp copies to each corner, so normals are stripped before assimp joins vertices.
#pragma once
#include <string>

#include "geometry/mesh_types.hpp"

namespace terron {

// p_body = rotation * (scale * p_file) + translation.
struct MeshTransform {
  double scale = 1.0;
  Mat3 rotation = Mat3::Identity();
  Vec3 translation = Vec3::Zero();

  // Rotations about the fixed x, then y, then z axes (R = Rz * Ry * Rx), angles in degrees.
  static MeshTransform from_euler_deg(double scale, const Vec3& rot_deg, const Vec3& translation);
  Vec3 apply(const Vec3& p) const { return rotation * (scale * p) + translation; }
};

// Throws terron::Error naming the file and the reason: missing file, empty file, unreadable
// or not a mesh (assimp's message), no triangles, non-finite vertex (index and value), bad
// scale. Points and lines in the file are ignored; polygons are triangulated. Vertices with
// exactly equal coordinates are merged across all meshes of the file.
TriangleMesh load_mesh(const std::string& path, const MeshTransform& t = MeshTransform{});

}  // namespace terron
