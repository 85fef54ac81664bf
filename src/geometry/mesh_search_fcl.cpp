// Candidate search through FCL 0.7 (OBBRSS bounding-volume tree + sphere collide), kept as a
// second implementation to measure the grid against (see mesh_search.hpp).
//
// Only FCL's yes/no detection per triangle is used: its contact geometry is wrong for this
// purpose (docs/model.md: negative depths, swapped objects, last-edge-not-nearest). FCL is asked
// with a slightly larger sphere and every hit is re-checked with the exact distance shared by
// all searches, so rounding inside FCL cannot make the sets differ at the boundary.
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>

#include <limits>

#include "core/error.hpp"
#include "geometry/mesh_search.hpp"

namespace terron {

struct FclMeshSearch::Impl {
  fcl::BVHModel<fcl::OBBRSSd> model;
};

FclMeshSearch::FclMeshSearch(TriangleMesh mesh)
    : MeshSearch(std::move(mesh)), impl_(std::make_unique<Impl>()) {
  std::vector<fcl::Vector3d> verts;
  verts.reserve(mesh_.vertices.size());
  for (const Vec3& p : mesh_.vertices) verts.emplace_back(p.x(), p.y(), p.z());
  std::vector<fcl::Triangle> tris;
  tris.reserve(mesh_.triangles.size());
  for (const auto& t : mesh_.triangles) tris.emplace_back(t[0], t[1], t[2]);
  auto& m = impl_->model;
  if (m.beginModel(static_cast<int>(tris.size()), static_cast<int>(verts.size())) != fcl::BVH_OK ||
      m.addSubModel(verts, tris) != fcl::BVH_OK || m.endModel() != fcl::BVH_OK) {
    throw Error("FclMeshSearch: FCL could not build its bounding-volume tree for the mesh");
  }
  m.computeLocalAABB();
}

FclMeshSearch::~FclMeshSearch() = default;

void FclMeshSearch::query(const Vec3& c, double r, std::vector<Index>& out) const {
  if (mesh_.triangles.empty() || !(r >= 0.0)) return;
  fcl::Sphered sphere(r * (1.0 + 1e-9) + 1e-300);
  fcl::Transform3d tf_sphere = fcl::Transform3d::Identity();
  tf_sphere.translation() = fcl::Vector3d(c.x(), c.y(), c.z());
  // Enough contacts for every triangle, so FCL never stops early; no contact geometry.
  fcl::CollisionRequestd request(mesh_.triangles.size(), false);
  fcl::CollisionResultd result;
  fcl::collide(&impl_->model, fcl::Transform3d::Identity(), &sphere, tf_sphere, request, result);
  for (std::size_t i = 0; i < result.numContacts(); ++i) {
    const fcl::Contactd& k = result.getContact(i);
    // FCL may return the pair in either order (docs/model.md); the mesh side carries the id.
    const int id = (k.o1 == &impl_->model) ? k.b1 : k.b2;
    if (within(static_cast<Index>(id), c, r)) out.push_back(static_cast<Index>(id));
  }
}

}  // namespace terron
