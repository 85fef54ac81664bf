// Candidate search: which triangles of a rigid tool mesh lie within a distance of a sphere
// centre. The engine calls it at neighbour-list rebuild with radius + skin, and then runs the
// exact contact (mesh_contact.hpp) only over those candidates every step.
//
// Each search keeps its own copy of the mesh in the body frame. A moving tool is handled by
// querying with the centre mapped into the body frame (candidates_world), so nothing is
// rebuilt when the tool moves.
//
// Implementations: GridMeshSearch (uniform grid of triangle bounding boxes, the default: docs/model.md
// measured 70-265 ns per query), FclMeshSearch (FCL 0.7 OBBRSS tree, kept for comparison; only
// its yes/no detection is used), BruteForceMeshSearch (reference for tests). All three
// filter with the same exact point-triangle distance, so they return identical sets.
#pragma once
#include <memory>
#include <vector>

#include "geometry/mesh_types.hpp"

namespace terron {

class MeshSearch {
 public:
  virtual ~MeshSearch() = default;

  // Appends, in ascending order, the triangles whose distance to c (body frame) is <= r.
  void candidates(const Vec3& c, double r, std::vector<Index>& out) const;
  std::vector<Index> candidates(const Vec3& c, double r) const;
  void candidates_world(const RigidPose& pose, const Vec3& c_world, double r,
                        std::vector<Index>& out) const {
    candidates(pose.to_body(c_world), r, out);
  }
  const TriangleMesh& mesh() const { return mesh_; }

 protected:
  explicit MeshSearch(TriangleMesh mesh) : mesh_(std::move(mesh)) {}
  // Appends matches in any order, each once.
  virtual void query(const Vec3& c, double r, std::vector<Index>& out) const = 0;
  bool within(Index tri, const Vec3& c, double r) const;  // the shared exact filter

  TriangleMesh mesh_;
};

class BruteForceMeshSearch final : public MeshSearch {
 public:
  explicit BruteForceMeshSearch(TriangleMesh mesh) : MeshSearch(std::move(mesh)) {}

 protected:
  void query(const Vec3& c, double r, std::vector<Index>& out) const override;
};

class GridMeshSearch final : public MeshSearch {
 public:
  // query_radius: the typical r of later queries (radius + skin). The cell edge is the larger
  // of the mean triangle size and 2*query_radius, so a query visits at most 2 cells per axis
  // for small triangles and large triangles are not copied into many cells.
  GridMeshSearch(TriangleMesh mesh, double query_radius);
  double cell_size() const { return h_; }
  std::array<int, 3> dims() const { return {n_[0], n_[1], n_[2]}; }

 protected:
  void query(const Vec3& c, double r, std::vector<Index>& out) const override;

 private:
  void build(double h);
  Vec3 origin_ = Vec3::Zero();
  double h_ = 1.0, inv_h_ = 1.0;
  int n_[3] = {1, 1, 1};
  std::vector<Aabb> box_;                      // per triangle
  std::vector<std::array<int, 3>> lo_cell_;    // per triangle, first cell it overlaps
  std::vector<Index> cell_start_, cell_tris_;  // CSR, cell id = i + n0*(j + n1*k)
};

class FclMeshSearch final : public MeshSearch {
 public:
  explicit FclMeshSearch(TriangleMesh mesh);
  ~FclMeshSearch() override;

 protected:
  void query(const Vec3& c, double r, std::vector<Index>& out) const override;

 private:
  struct Impl;  // keeps FCL's headers (and its Eigen alignment) out of this header
  std::unique_ptr<Impl> impl_;
};

enum class MeshSearchKind { kGrid, kFcl, kBruteForce };
std::unique_ptr<MeshSearch> make_mesh_search(MeshSearchKind kind, TriangleMesh mesh,
                                             double query_radius);

}  // namespace terron
