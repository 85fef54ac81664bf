// Mesh check and repair with CGAL Polygon_mesh_processing (see mesh_check.hpp).
//
// The mesh goes through CGAL as a polygon soup: orient_polygon_soup first, then
// polygon_soup_to_polygon_mesh, because Surface_mesh::add_face silently drops faces whose
// orientation disagrees with their neighbours (docs/model.md), which would hide exactly the
// defects this file is meant to report.
#include "geometry/mesh_check.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/error.hpp"

namespace terron {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Tri = std::array<Index, 3>;
using Poly = std::vector<std::size_t>;

// Twice the area below this fraction of the longest edge squared: a sliver whose height is a
// 1e-12 fraction of its length has no usable normal, and its closest-point regions are noise.
constexpr double kDegenerateRel = 1e-12;

bool is_degenerate(const TriangleMesh& m, const Tri& t) {
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
  const Vec3& a = m.vertices[t[0]];
  const Vec3& b = m.vertices[t[1]];
  const Vec3& c = m.vertices[t[2]];
  const double longest2 =
      std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  return (b - a).cross(c - a).norm() <= kDegenerateRel * longest2;
}

// Same cyclic order (true) or reversed (false); both triangles have the same vertex set.
bool same_orientation(const Tri& a, const Tri& b) {
  for (int s = 0; s < 3; ++s) {
    if (a[0] == b[s] && a[1] == b[(s + 1) % 3]) return true;
  }
  return false;
}

// Records where orient_polygon_soup copied a point, so repaired triangles can refer back to
// the caller's vertices (a split non-manifold vertex is still one vertex for the engine).
struct OriginVisitor : PMP::Default_orientation_visitor {
  std::vector<std::size_t>* origin;
  void duplicated_vertex(std::size_t from, std::size_t to) {
    if (origin->size() <= to) origin->resize(to + 1);
    (*origin)[to] = (*origin)[from];
  }
};

double signed_volume6(const TriangleMesh& m, const Tri& t) {
  return m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]]));
}

void validate(const TriangleMesh& mesh) {
  const auto n = static_cast<Index>(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (Index v : mesh.triangles[i]) {
      if (v < 0 || v >= n) {
        throw Error("mesh check: triangle " + std::to_string(i) + " refers to vertex " +
                    std::to_string(v) + " but the mesh has " + std::to_string(n) + " vertices");
      }
      if (!mesh.vertices[v].allFinite()) {
        throw Error("mesh check: vertex " + std::to_string(v) + " (used by triangle " +
                    std::to_string(i) + ") is not finite");
      }
    }
  }
}

// Welds exact coordinate duplicates, so a mesh built without shared vertices gets the same
// treatment as a welded one (repeated positions become repeated indices). Returns each
// vertex's first copy.
std::vector<Index> weld_vertices(const TriangleMesh& mesh, MeshReport& rep) {
  std::map<std::array<double, 3>, Index> first_at;
  std::vector<Index> canon(mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3& p = mesh.vertices[v];
    const std::array<double, 3> key{p.x() + 0.0, p.y() + 0.0, p.z() + 0.0};  // -0 == +0
    canon[v] = first_at.try_emplace(key, static_cast<Index>(v)).first->second;
  }
  rep.vertices_merged = mesh.vertices.size() - first_at.size();
  return canon;
}

// The triangles on welded vertices, less the degenerate ones and repeats of the same vertex set.
std::vector<Tri> kept_triangles(const TriangleMesh& mesh, const std::vector<Index>& canon,
                                MeshReport& rep) {
  std::vector<Tri> kept;
  kept.reserve(mesh.triangles.size());
  std::set<Tri> seen;
  for (Tri t : mesh.triangles) {
    for (Index& v : t) v = canon[v];
    if (is_degenerate(mesh, t)) {
      ++rep.degenerate_removed;
      continue;
    }
    Tri key = t;
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) {
      ++rep.duplicates_removed;
      continue;
    }
    kept.push_back(t);
  }
  if (kept.empty()) {
    throw Error("mesh check: no triangle left after removing " +
                std::to_string(rep.degenerate_removed) + " degenerate and " +
                std::to_string(rep.duplicates_removed) + " duplicate triangles");
  }
  return kept;
}

// Compacts vertices so the soup has no isolated points (they would be kept as vertices);
// renumbers `kept` accordingly.
void compact_vertices(TriangleMesh& mesh, std::vector<Tri>& kept, MeshReport& rep) {
  std::vector<Index> new_id(mesh.vertices.size(), -1);
  std::vector<Vec3> verts;
  for (Tri& t : kept) {
    for (Index& v : t) {
      if (new_id[v] < 0) {
        new_id[v] = static_cast<Index>(verts.size());
        verts.push_back(mesh.vertices[v]);
      }
      v = new_id[v];
    }
  }
  rep.unused_vertices_removed = mesh.vertices.size() - rep.vertices_merged - verts.size();
  mesh.vertices = std::move(verts);
}

// The mesh as a CGAL polygon soup, consistently oriented; origin[p] is the mesh vertex that
// soup point p is a copy of.
struct Soup {
  std::vector<Point> points;
  std::vector<Poly> polys;
  std::vector<std::size_t> origin;
};

Soup oriented_soup(const TriangleMesh& mesh, const std::vector<Tri>& kept, MeshReport& rep) {
  Soup s;
  s.points.reserve(mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) s.points.emplace_back(p.x(), p.y(), p.z());
  s.polys.reserve(kept.size());
  for (const Tri& t : kept)
    s.polys.push_back({std::size_t(t[0]), std::size_t(t[1]), std::size_t(t[2])});
  s.origin.resize(s.points.size());
  for (std::size_t i = 0; i < s.origin.size(); ++i) s.origin[i] = i;
  OriginVisitor visitor;
  visitor.origin = &s.origin;
  rep.manifold = PMP::orient_polygon_soup(s.points, s.polys, CGAL::parameters::visitor(visitor));
  s.origin.resize(s.points.size());
  if (!PMP::is_polygon_soup_a_polygon_mesh(s.polys)) {
    throw Error("mesh check: the surface cannot be made manifold by splitting vertices");
  }
  return s;
}

// The soup as a Surface_mesh, turned outward when it is closed.
void build_surface(const Soup& soup, SurfaceMesh& sm, MeshReport& rep) {
  PMP::polygon_soup_to_polygon_mesh(soup.points, soup.polys, sm);
  // A fresh Surface_mesh numbers vertices and faces in soup order (one vertex per point,
  // one face per polygon), which read_back relies on.
  if (sm.number_of_faces() != soup.polys.size() || sm.number_of_vertices() != soup.points.size()) {
    throw Error("mesh check: CGAL built a different number of faces or vertices than given");
  }
  rep.closed = CGAL::is_closed(sm);
  if (rep.closed) PMP::orient(sm);  // outward, each connected component
}

// The oriented faces of sm, on the caller's vertices.
void read_back(const SurfaceMesh& sm, const Soup& soup, std::vector<Tri>& kept) {
  std::vector<Tri> soup_tris(soup.polys.size());  // oriented, in CGAL's (possibly split) ids
  for (SurfaceMesh::Face_index f : sm.faces()) {
    int k = 0;
    for (SurfaceMesh::Vertex_index v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      soup_tris[f.idx()][k++] = static_cast<Index>(v.idx());
    }
  }
  for (std::size_t i = 0; i < soup_tris.size(); ++i) {
    for (int k = 0; k < 3; ++k) kept[i][k] = static_cast<Index>(soup.origin[soup_tris[i][k]]);
  }
}

// An open component has no inside, so either orientation is valid: keep the one most of
// its input faces had, so the flip count reports the real defects. A closed component of
// an otherwise open mesh is turned outward by the sign of its enclosed volume.
void orient_open_components(SurfaceMesh& sm, const TriangleMesh& mesh,
                            const std::vector<Tri>& input, std::vector<Tri>& kept) {
  auto fcc = sm.add_property_map<SurfaceMesh::Face_index, std::size_t>("f:cc").first;
  const std::size_t ncc = PMP::connected_components(sm, fcc);
  std::vector<std::size_t> size(ncc, 0), disagree(ncc, 0);
  std::vector<bool> has_border(ncc, false);
  std::vector<double> vol6(ncc, 0.0);
  for (SurfaceMesh::Face_index f : sm.faces()) {
    const std::size_t c = fcc[f];
    ++size[c];
    if (!same_orientation(kept[f.idx()], input[f.idx()])) ++disagree[c];
    vol6[c] += signed_volume6(mesh, kept[f.idx()]);
    for (auto h : CGAL::halfedges_around_face(sm.halfedge(f), sm)) {
      if (sm.is_border(sm.opposite(h))) has_border[c] = true;
    }
  }
  for (SurfaceMesh::Face_index f : sm.faces()) {
    const std::size_t c = fcc[f];
    const bool reverse = has_border[c] ? 2 * disagree[c] > size[c] : vol6[c] < 0.0;
    if (reverse) std::swap(kept[f.idx()][1], kept[f.idx()][2]);
  }
}

}  // namespace

MeshReport check_and_repair(TriangleMesh& mesh) {
  validate(mesh);
  MeshReport rep;
  rep.triangles_in = mesh.triangles.size();
  const std::vector<Index> canon = weld_vertices(mesh, rep);
  std::vector<Tri> kept = kept_triangles(mesh, canon, rep);
  compact_vertices(mesh, kept, rep);
  const std::vector<Tri> input = kept;

  const Soup soup = oriented_soup(mesh, kept, rep);
  SurfaceMesh sm;
  build_surface(soup, sm, rep);
  read_back(sm, soup, kept);
  if (!rep.closed) orient_open_components(sm, mesh, input, kept);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (!same_orientation(kept[i], input[i])) ++rep.flipped;
  }

  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
  PMP::self_intersections(sm, std::back_inserter(pairs));
  rep.self_intersections = pairs.size();
  rep.area = PMP::area(sm);
  rep.volume = rep.closed ? PMP::volume(sm) : std::numeric_limits<double>::quiet_NaN();

  mesh.triangles = std::move(kept);
  const Aabb box = mesh.bounds();
  rep.bbox_min = box.min;
  rep.bbox_max = box.max;
  return rep;
}

std::string MeshReport::summary() const {
  std::ostringstream s;
  s.precision(6);
  s << "Mesh check: " << triangles_in << " triangles read; removed " << degenerate_removed
    << " degenerate (zero-area or repeated-vertex) and " << duplicates_removed
    << " duplicate triangles";
  if (vertices_merged > 0) s << "; merged " << vertices_merged << " coincident vertices";
  if (unused_vertices_removed > 0)
    s << "; dropped " << unused_vertices_removed << " unused vertices";
  s << "; reversed " << flipped << " faces to make the orientation consistent";
  if (!manifold) s << " (non-manifold vertices or edges had to be split)";
  s << ". The surface is " << (closed ? "closed" : "open (it has boundary edges)") << ", with "
    << self_intersections << " self-intersecting triangle pairs; area " << area << " m^2";
  if (closed) s << ", enclosed volume " << volume << " m^3";
  s << "; bounding box [" << bbox_min.x() << ", " << bbox_min.y() << ", " << bbox_min.z()
    << "] to [" << bbox_max.x() << ", " << bbox_max.y() << ", " << bbox_max.z() << "] m.";
  return s.str();
}

}  // namespace terron
