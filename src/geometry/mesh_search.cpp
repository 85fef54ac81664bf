// Candidate search over a uniform grid of triangle bounding boxes, plus the brute-force
// reference (see mesh_search.hpp). The FCL implementation is in mesh_search_fcl.cpp.
#include "geometry/mesh_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "geometry/mesh_contact.hpp"

namespace terron {

void MeshSearch::candidates(const Vec3& c, double r, std::vector<Index>& out) const {
  const std::size_t base = out.size();
  query(c, r, out);
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(base), out.end());
}

std::vector<Index> MeshSearch::candidates(const Vec3& c, double r) const {
  std::vector<Index> out;
  candidates(c, r, out);
  return out;
}

bool MeshSearch::within(Index t, const Vec3& c, double r) const {
  const ClosestPoint cp =
      closest_point_on_triangle(c, mesh_.corner(t, 0), mesh_.corner(t, 1), mesh_.corner(t, 2));
  return (c - cp.point).squaredNorm() <= r * r;
}

void BruteForceMeshSearch::query(const Vec3& c, double r, std::vector<Index>& out) const {
  for (std::size_t t = 0; t < mesh_.num_triangles(); ++t) {
    if (within(static_cast<Index>(t), c, r)) out.push_back(static_cast<Index>(t));
  }
}

GridMeshSearch::GridMeshSearch(TriangleMesh mesh, double query_radius)
    : MeshSearch(std::move(mesh)) {
  const std::size_t nt = mesh_.num_triangles();
  if (!(query_radius >= 0.0) || !std::isfinite(query_radius)) {
    throw Error("GridMeshSearch: query radius must be finite and >= 0, got " +
                std::to_string(query_radius));
  }
  box_.resize(nt);
  double mean_extent = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    const Vec3 &a = mesh_.corner(t, 0), &b = mesh_.corner(t, 1), &c = mesh_.corner(t, 2);
    box_[t].min = a.cwiseMin(b).cwiseMin(c);
    box_[t].max = a.cwiseMax(b).cwiseMax(c);
    mean_extent += (box_[t].max - box_[t].min).maxCoeff();
  }
  if (nt > 0) mean_extent /= static_cast<double>(nt);
  double h = std::max(mean_extent, 2.0 * query_radius);
  if (!(h > 0.0)) h = 1.0;  // all points coincide: any cell size works
  build(h);
}

void GridMeshSearch::build(double h) {
  const std::size_t nt = box_.size();
  const double inf = std::numeric_limits<double>::infinity();
  Vec3 lo = Vec3::Constant(inf), hi = Vec3::Constant(-inf);
  for (const Aabb& b : box_) {
    lo = lo.cwiseMin(b.min);
    hi = hi.cwiseMax(b.max);
  }
  if (nt == 0) lo = hi = Vec3::Zero();
  // Bounded memory for meshes with a few large and many tiny triangles: grow cells until the
  // grid has at most ~8 cells per triangle.
  const double max_cells = 8.0 * static_cast<double>(nt) + 1024.0;
  for (;;) {
    double total = 1.0;
    for (int a = 0; a < 3; ++a) total *= std::max(1.0, std::ceil((hi[a] - lo[a]) / h));
    if (total <= max_cells) break;
    h *= 1.01 * std::cbrt(total / max_cells);
  }
  h_ = h;
  inv_h_ = 1.0 / h;
  origin_ = lo;
  for (int a = 0; a < 3; ++a) {
    n_[a] = static_cast<int>(std::max(1.0, std::ceil((hi[a] - lo[a]) / h)));
  }

  auto cell_of = [this](double x, int a) {
    const double f = std::floor((x - origin_[a]) * inv_h_);
    return static_cast<int>(std::clamp(f, 0.0, static_cast<double>(n_[a] - 1)));
  };
  lo_cell_.resize(nt);
  std::vector<std::array<int, 3>> hi_cell(nt);
  const std::size_t ncell = static_cast<std::size_t>(n_[0]) * n_[1] * n_[2];
  cell_start_.assign(ncell + 1, 0);
  auto for_cells = [this](const std::array<int, 3>& l, const std::array<int, 3>& u, auto&& f) {
    for (int k = l[2]; k <= u[2]; ++k)
      for (int j = l[1]; j <= u[1]; ++j)
        for (int i = l[0]; i <= u[0]; ++i)
          f(static_cast<std::size_t>(i) +
            static_cast<std::size_t>(n_[0]) * (j + std::size_t(n_[1]) * k));
  };
  for (std::size_t t = 0; t < nt; ++t) {
    for (int a = 0; a < 3; ++a) {
      lo_cell_[t][a] = cell_of(box_[t].min[a], a);
      hi_cell[t][a] = cell_of(box_[t].max[a], a);
    }
    for_cells(lo_cell_[t], hi_cell[t], [&](std::size_t cell) { ++cell_start_[cell + 1]; });
  }
  for (std::size_t i = 0; i < ncell; ++i) cell_start_[i + 1] += cell_start_[i];
  cell_tris_.resize(cell_start_.back());
  std::vector<Index> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t t = 0; t < nt; ++t) {
    for_cells(lo_cell_[t], hi_cell[t],
              [&](std::size_t cell) { cell_tris_[fill[cell]++] = static_cast<Index>(t); });
  }
}

void GridMeshSearch::query(const Vec3& c, double r, std::vector<Index>& out) const {
  int ql[3], qh[3];
  for (int a = 0; a < 3; ++a) {
    const double l = (c[a] - r - origin_[a]) * inv_h_;
    const double u = (c[a] + r - origin_[a]) * inv_h_;
    // Outside the grid on one axis means outside every triangle's box (and catches NaN).
    if (!(u >= 0.0 && l <= static_cast<double>(n_[a]))) return;
    const double top = static_cast<double>(n_[a] - 1);
    ql[a] = static_cast<int>(std::clamp(std::floor(l), 0.0, top));
    qh[a] = static_cast<int>(std::clamp(std::floor(u), 0.0, top));
  }
  const double r2 = r * r;
  for (int k = ql[2]; k <= qh[2]; ++k) {
    for (int j = ql[1]; j <= qh[1]; ++j) {
      for (int i = ql[0]; i <= qh[0]; ++i) {
        const std::size_t cell = static_cast<std::size_t>(i) +
                                 static_cast<std::size_t>(n_[0]) * (j + std::size_t(n_[1]) * k);
        for (Index s = cell_start_[cell]; s < cell_start_[cell + 1]; ++s) {
          const Index t = cell_tris_[s];
          // A triangle spanning several visited cells is reported only from the first cell
          // that both it and the query cover, so no per-query "seen" set is needed.
          const auto& lc = lo_cell_[t];
          if (std::max(lc[0], ql[0]) != i || std::max(lc[1], ql[1]) != j ||
              std::max(lc[2], ql[2]) != k) {
            continue;
          }
          const Vec3 d = (box_[t].min - c).cwiseMax(c - box_[t].max).cwiseMax(0.0);
          if (d.squaredNorm() > r2) continue;
          if (within(t, c, r)) out.push_back(t);
        }
      }
    }
  }
}

std::unique_ptr<MeshSearch> make_mesh_search(MeshSearchKind kind, TriangleMesh mesh,
                                             double query_radius) {
  switch (kind) {
    case MeshSearchKind::kFcl:
      return std::make_unique<FclMeshSearch>(std::move(mesh));
    case MeshSearchKind::kBruteForce:
      return std::make_unique<BruteForceMeshSearch>(std::move(mesh));
    default:
      return std::make_unique<GridMeshSearch>(std::move(mesh), query_radius);
  }
}

}  // namespace terron
