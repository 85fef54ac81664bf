// Exact sphere-triangle-mesh contact geometry for rigid tools: closest point on a triangle with
// its Voronoi region (Ericson, Real-Time Collision Detection, 2005, section 5.1.5), the mesh
// topology needed to decide which of several touched triangles owns a contact, and the
// velocity of a point of a moving rigid mesh.
//
// Everything is in the mesh body frame (see RigidPose); to_world() maps a contact out.
//
// One contact per sphere per smooth patch: a sphere on a plate cut into many triangles
// touches several of them, but only one point of the surface is nearest. A triangle whose
// nearest point lies on an edge or vertex only owns the contact if every triangle sharing
// that edge/vertex has its nearest point there too (the Voronoi-region rule of docs/model.md);
// otherwise a neighbour has a nearer point and owns it.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "geometry/mesh_types.hpp"

namespace terron {

enum class FeatureType : std::uint8_t { kFace = 0, kEdge = 1, kVertex = 2, kPatch = 3 };

// Edge k joins corners k and (k+1)%3; vertex k is corner k.
struct TriangleRegion {
  FeatureType type = FeatureType::kFace;
  int k = 0;
};

struct ClosestPoint {
  Vec3 point;
  TriangleRegion region;
};

ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// A feature key is type (2 high bits) + id (face: triangle, edge: global edge id, vertex:
// welded vertex id, patch: smooth-patch id). Stable for the life of the mesh.
inline std::uint64_t make_feature_key(FeatureType type, std::uint64_t id) {
  return (static_cast<std::uint64_t>(type) << 62) | id;
}
inline FeatureType feature_key_type(std::uint64_t key) {
  return static_cast<FeatureType>(key >> 62);
}
inline std::uint64_t feature_key_id(std::uint64_t key) { return key & ((1ULL << 62) - 1); }

// Built once per mesh (body frame; rigid motion never changes it).
class MeshTopology {
 public:
  // Vertices with identical coordinates are welded. Triangles across an edge shared by
  // exactly two of them whose normals differ by less than crease_angle_deg belong to one
  // smooth patch.
  explicit MeshTopology(const TriangleMesh& mesh, double crease_angle_deg = 10.0);

  std::size_t num_triangles() const { return tri_edge_.size(); }
  std::size_t num_edges() const { return edge_start_.size() - 1; }
  std::size_t num_vertices() const { return vertex_start_.size() - 1; }  // welded
  std::size_t num_patches() const { return num_patches_; }

  Index welded_vertex(Index tri, int k) const { return tri_vertex_[tri][k]; }
  Index edge(Index tri, int k) const { return tri_edge_[tri][k]; }
  std::pair<const Index*, const Index*> edge_triangles(Index e) const {
    return {edge_tris_.data() + edge_start_[e], edge_tris_.data() + edge_start_[e + 1]};
  }
  std::pair<const Index*, const Index*> vertex_triangles(Index v) const {
    return {vertex_tris_.data() + vertex_start_[v], vertex_tris_.data() + vertex_start_[v + 1]};
  }
  const Vec3& normal(Index tri) const { return normal_[tri]; }  // zero if degenerate
  Index patch(Index tri) const { return tri_patch_[tri]; }

  std::uint64_t feature_key(Index tri, TriangleRegion region) const;
  // The patch key when the feature lies inside one smooth patch (a face, an edge between
  // two smoothly joined triangles or on the patch rim, a vertex all of whose triangles are
  // in the patch); else the feature key (a crease edge, a corner). A sphere sliding over a
  // finely cut plate keeps one patch key while its feature key changes, so tangential
  // history keyed on it survives.
  std::uint64_t patch_key(Index tri, TriangleRegion region) const;

 private:
  std::vector<std::array<Index, 3>> tri_vertex_;
  std::vector<std::array<Index, 3>> tri_edge_;
  std::vector<Index> edge_start_, edge_tris_;
  std::vector<Index> vertex_start_, vertex_tris_;
  std::vector<Vec3> normal_;
  std::vector<Index> tri_patch_;
  std::vector<Index> edge_patch_, vertex_patch_;  // -1 where not inside one patch
  std::size_t num_patches_ = 0;
};

struct MeshContact {
  Vec3 point;      // on the surface
  Vec3 normal;     // unit, from the surface toward the sphere centre
  double overlap;  // radius - distance; > 0 means touching
  Index triangle;  // a triangle owning the feature (the lowest index among equal candidates)
  FeatureType type;
  std::uint64_t feature_key;
  std::uint64_t patch_key;
};

// Appends the touching contacts (overlap > 0) of a sphere (centre in the body frame) against
// the candidate triangles (e.g. from MeshSearch at the last neighbour rebuild). Appends
// nothing when no candidate is touched. Candidates must be valid triangle indices of `mesh`
// (from which `topo` was built); they may be in any order and include triangles far away,
// and the result does not depend on their order. Thread-safe.
void sphere_mesh_contacts(const TriangleMesh& mesh, const MeshTopology& topo, const Vec3& centre,
                          double radius, const Index* candidates, std::size_t num_candidates,
                          std::vector<MeshContact>& out);
std::vector<MeshContact> sphere_mesh_contacts(const TriangleMesh& mesh, const MeshTopology& topo,
                                              const Vec3& centre, double radius,
                                              const std::vector<Index>& candidates);

inline MeshContact to_world(const MeshContact& c, const RigidPose& pose) {
  MeshContact w = c;
  w.point = pose.to_world(c.point);
  w.normal = pose.dir_to_world(c.normal);
  return w;
}

// Velocity of the point p of a rigid body moving with linear velocity v0 at p_ref and
// angular velocity omega: v = v0 + omega x (p - p_ref). All in one frame (usually world).
inline Vec3 rigid_point_velocity(const Vec3& v0, const Vec3& omega, const Vec3& p_ref,
                                 const Vec3& p) {
  return v0 + omega.cross(p - p_ref);
}

}  // namespace terron
