// Sphere-mesh contact geometry (see mesh_contact.hpp).
//
// Closest point on triangle ABC to P (Ericson 2005, 5.1.5). With ab = B-A, ac = C-A:
//   d1 = ab.(P-A), d2 = ac.(P-A)           vertex A  if d1 <= 0 and d2 <= 0
//   d3 = ab.(P-B), d4 = ac.(P-B)           vertex B  if d3 >= 0 and d4 <= d3
//   d5 = ab.(P-C), d6 = ac.(P-C)           vertex C  if d6 >= 0 and d5 <= d6
//   vc = d1 d4 - d3 d2                     edge AB   if vc <= 0, d1 >= 0, d3 <= 0:
//                                                    Q = A + ab d1/(d1-d3)
//   vb = d5 d2 - d1 d6                     edge AC   if vb <= 0, d2 >= 0, d6 <= 0:
//                                                    Q = A + ac d2/(d2-d6)
//   va = d3 d6 - d5 d4                     edge BC   if va <= 0, d4-d3 >= 0, d5-d6 >= 0:
//                                                    Q = B + (C-B) (d4-d3)/((d4-d3)+(d5-d6))
//   otherwise face:                        Q = A + ab vb/(va+vb+vc) + ac vc/(va+vb+vc)
// va, vb, vc are the barycentric coordinates of P's projection times |ab x ac|^2, so every
// region test is linear in P: it is decided correctly except within rounding of a region
// boundary, where the candidate points coincide to rounding anyway.
//
// Ownership rule. A face contact is a local minimum of distance and is kept. An edge/vertex
// contact at Q from triangle T is kept only if every other triangle sharing that feature has
// its own closest point at Q too (within tol). A triangle sharing the feature contains Q, so a
// different closest point is a strictly nearer one (triangles are convex): then T's contact
// is not a local minimum and the nearer triangle owns the contact. Comparing points, not
// distances, matters: distances differ only to second order in how far P is from the
// region boundary, so a distance test cannot separate nearly tied features in floating
// point, while the points differ to first order. Contacts that survive and lie at the same
// point (a feature reported by several triangles, or a tie at a region boundary) are merged.
#include "geometry/mesh_contact.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace terron {
namespace {

ClosestPoint closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b, int edge_k) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  if (t <= 0.0) return {a, {FeatureType::kVertex, edge_k}};
  if (t >= 1.0) return {b, {FeatureType::kVertex, (edge_k + 1) % 3}};
  return {a + t * ab, {FeatureType::kEdge, edge_k}};
}

// A zero-area triangle has no face region; its nearest point is on one of its sides.
ClosestPoint closest_on_degenerate(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const ClosestPoint e[3] = {closest_on_segment(p, a, b, 0), closest_on_segment(p, b, c, 1),
                             closest_on_segment(p, c, a, 2)};
  int best = 0;
  for (int k = 1; k < 3; ++k) {
    if ((p - e[k].point).squaredNorm() < (p - e[best].point).squaredNorm()) best = k;
  }
  return e[best];
}

struct Raw {
  Index tri;
  ClosestPoint cp;
  std::uint64_t key;
};

struct UnionFind {
  std::vector<Index> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  Index find(Index x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(Index a, Index b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// CSR from (key, triangle) pairs sorted by key then triangle; a triangle listed twice for one
// key (a degenerate triangle) is kept once. Returns the key of each group.
std::vector<std::uint64_t> build_csr(std::vector<std::pair<std::uint64_t, Index>>& items,
                                     std::vector<Index>& start, std::vector<Index>& tris) {
  std::sort(items.begin(), items.end());
  std::vector<std::uint64_t> keys;
  start.clear();
  tris.clear();
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i == 0 || items[i].first != items[i - 1].first) {
      keys.push_back(items[i].first);
      start.push_back(static_cast<Index>(tris.size()));
    } else if (items[i].second == items[i - 1].second) {
      continue;
    }
    tris.push_back(items[i].second);
  }
  start.push_back(static_cast<Index>(tris.size()));
  return keys;
}

}  // namespace

ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, {FeatureType::kVertex, 0}};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, {FeatureType::kVertex, 1}};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    return {a + (d1 / (d1 - d3)) * ab, {FeatureType::kEdge, 0}};
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, {FeatureType::kVertex, 2}};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    return {a + (d2 / (d2 - d6)) * ac, {FeatureType::kEdge, 2}};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), {FeatureType::kEdge, 1}};
  }
  const double denom = va + vb + vc;
  if (!(denom > 0.0)) return closest_on_degenerate(p, a, b, c);
  return {a + (vb / denom) * ab + (vc / denom) * ac, {FeatureType::kFace, 0}};
}

MeshTopology::MeshTopology(const TriangleMesh& mesh, double crease_angle_deg) {
  const std::size_t nt = mesh.triangles.size();
  std::map<std::array<double, 3>, Index> weld;
  std::vector<Index> weld_of(mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3& p = mesh.vertices[v];
    const std::array<double, 3> key{p.x() + 0.0, p.y() + 0.0, p.z() + 0.0};  // -0 == +0
    weld_of[v] = weld.try_emplace(key, static_cast<Index>(weld.size())).first->second;
  }

  tri_vertex_.resize(nt);
  normal_.resize(nt);
  std::vector<std::pair<std::uint64_t, Index>> edge_items;
  edge_items.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) tri_vertex_[t][k] = weld_of[mesh.triangles[t][k]];
    const Vec3 n =
        (mesh.corner(t, 1) - mesh.corner(t, 0)).cross(mesh.corner(t, 2) - mesh.corner(t, 0));
    normal_[t] = n.norm() > 0.0 ? Vec3(n / n.norm()) : Vec3::Zero();
    for (int k = 0; k < 3; ++k) {
      const auto u = static_cast<std::uint64_t>(tri_vertex_[t][k]);
      const auto w = static_cast<std::uint64_t>(tri_vertex_[t][(k + 1) % 3]);
      edge_items.emplace_back((std::min(u, w) << 32) | std::max(u, w), static_cast<Index>(t));
    }
  }
  const std::vector<std::uint64_t> edge_keys = build_csr(edge_items, edge_start_, edge_tris_);

  // Vertex fans by counting sort over welded ids (unreferenced vertices get empty fans).
  auto repeated = [&](std::size_t t, int k) {
    return (k > 0 && tri_vertex_[t][k] == tri_vertex_[t][0]) ||
           (k > 1 && tri_vertex_[t][k] == tri_vertex_[t][1]);
  };
  vertex_start_.assign(weld.size() + 1, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      if (!repeated(t, k)) ++vertex_start_[tri_vertex_[t][k] + 1];
    }
  }
  std::partial_sum(vertex_start_.begin(), vertex_start_.end(), vertex_start_.begin());
  vertex_tris_.resize(vertex_start_.back());
  std::vector<Index> fill(vertex_start_.begin(), vertex_start_.end() - 1);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      if (!repeated(t, k)) vertex_tris_[fill[tri_vertex_[t][k]]++] = static_cast<Index>(t);
    }
  }

  tri_edge_.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const auto u = static_cast<std::uint64_t>(tri_vertex_[t][k]);
      const auto w = static_cast<std::uint64_t>(tri_vertex_[t][(k + 1) % 3]);
      const std::uint64_t key = (std::min(u, w) << 32) | std::max(u, w);
      tri_edge_[t][k] = static_cast<Index>(
          std::lower_bound(edge_keys.begin(), edge_keys.end(), key) - edge_keys.begin());
    }
  }

  // Smooth patches. Orientation may be inconsistent (an unrepaired mesh): two triangles that
  // run through their shared edge in the same direction have opposite normals for one surface.
  const double cos_crease = std::cos(crease_angle_deg * M_PI / 180.0);
  UnionFind uf(nt);
  for (std::size_t e = 0; e < num_edges(); ++e) {
    if (edge_start_[e + 1] - edge_start_[e] != 2) continue;  // rim or non-manifold: a crease
    const Index t1 = edge_tris_[edge_start_[e]], t2 = edge_tris_[edge_start_[e] + 1];
    const auto u = static_cast<Index>(edge_keys[e] >> 32);
    const auto w = static_cast<Index>(edge_keys[e] & 0xffffffffULL);
    auto runs_forward = [&](Index t) {
      for (int k = 0; k < 3; ++k) {
        if (tri_vertex_[t][k] == u && tri_vertex_[t][(k + 1) % 3] == w) return true;
      }
      return false;
    };
    const double sign = runs_forward(t1) == runs_forward(t2) ? -1.0 : 1.0;
    if (normal_[t1].squaredNorm() > 0.0 && sign * normal_[t1].dot(normal_[t2]) >= cos_crease) {
      uf.unite(t1, t2);
    }
  }
  std::vector<Index> root_id(nt, -1);
  tri_patch_.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    Index& id = root_id[uf.find(static_cast<Index>(t))];
    if (id < 0) id = static_cast<Index>(num_patches_++);
    tri_patch_[t] = id;
  }
  auto common_patch = [&](const std::vector<Index>& start, const std::vector<Index>& tris,
                          std::size_t i) {
    if (start[i] == start[i + 1]) return Index(-1);
    const Index p = tri_patch_[tris[start[i]]];
    for (Index j = start[i]; j < start[i + 1]; ++j) {
      if (tri_patch_[tris[j]] != p) return Index(-1);
    }
    return p;
  };
  edge_patch_.resize(num_edges());
  for (std::size_t e = 0; e < num_edges(); ++e) {
    edge_patch_[e] = common_patch(edge_start_, edge_tris_, e);
  }
  vertex_patch_.resize(num_vertices());
  for (std::size_t v = 0; v < num_vertices(); ++v) {
    vertex_patch_[v] = common_patch(vertex_start_, vertex_tris_, v);
  }
}

std::uint64_t MeshTopology::feature_key(Index tri, TriangleRegion r) const {
  switch (r.type) {
    case FeatureType::kEdge:
      return make_feature_key(FeatureType::kEdge, static_cast<std::uint64_t>(edge(tri, r.k)));
    case FeatureType::kVertex:
      return make_feature_key(FeatureType::kVertex,
                              static_cast<std::uint64_t>(welded_vertex(tri, r.k)));
    default:
      return make_feature_key(FeatureType::kFace, static_cast<std::uint64_t>(tri));
  }
}

std::uint64_t MeshTopology::patch_key(Index tri, TriangleRegion r) const {
  Index p = tri_patch_[tri];
  if (r.type == FeatureType::kEdge) p = edge_patch_[edge(tri, r.k)];
  if (r.type == FeatureType::kVertex) p = vertex_patch_[welded_vertex(tri, r.k)];
  return p >= 0 ? make_feature_key(FeatureType::kPatch, static_cast<std::uint64_t>(p))
                : feature_key(tri, r);
}

void sphere_mesh_contacts(const TriangleMesh& mesh, const MeshTopology& topo, const Vec3& centre,
                          double radius, const Index* candidates, std::size_t num_candidates,
                          std::vector<MeshContact>& out) {
  thread_local std::vector<Raw> raw;
  raw.clear();
  const double r2 = radius * radius;
  auto closest = [&](Index t) {
    return closest_point_on_triangle(centre, mesh.corner(t, 0), mesh.corner(t, 1),
                                     mesh.corner(t, 2));
  };
  for (std::size_t i = 0; i < num_candidates; ++i) {
    const Index t = candidates[i];
    const ClosestPoint cp = closest(t);
    if ((centre - cp.point).squaredNorm() < r2) raw.push_back({t, cp, 0});
  }
  if (raw.empty()) return;
  // Triangle order makes the merge below pick the same owner whatever the candidate order.
  std::sort(raw.begin(), raw.end(), [](const Raw& a, const Raw& b) { return a.tri < b.tri; });
  raw.erase(std::unique(raw.begin(), raw.end(),
                        [](const Raw& a, const Raw& b) { return a.tri == b.tri; }),
            raw.end());

  // Well above the rounding of closest points (~1e-16 of the coordinates), well below any
  // length that matters for a contact.
  const double tol = 1e-9 * radius + 1e-13 * centre.lpNorm<Eigen::Infinity>();
  const double tol2 = tol * tol;
  const std::size_t base = out.size();
  for (Raw& c : raw) {
    const TriangleRegion reg = c.cp.region;
    c.key = topo.feature_key(c.tri, reg);
    if (reg.type != FeatureType::kFace) {
      const auto [first, last] = reg.type == FeatureType::kEdge
                                     ? topo.edge_triangles(topo.edge(c.tri, reg.k))
                                     : topo.vertex_triangles(topo.welded_vertex(c.tri, reg.k));
      bool owned = true;
      for (const Index* s = first; s != last && owned; ++s) {
        if (*s == c.tri) continue;
        // A sharer contains the point, so it is at most as far and, if it is a candidate,
        // already in raw; otherwise evaluate it here rather than trust the candidate list.
        auto it = std::lower_bound(raw.begin(), raw.end(), *s,
                                   [](const Raw& a, Index t) { return a.tri < t; });
        const Vec3 q = (it != raw.end() && it->tri == *s) ? it->cp.point : closest(*s).point;
        owned = (q - c.cp.point).squaredNorm() <= tol2;
      }
      if (!owned) continue;
    }

    MeshContact m;
    m.triangle = c.tri;
    m.type = reg.type;
    m.feature_key = c.key;
    m.patch_key = topo.patch_key(c.tri, reg);
    const Vec3& n = topo.normal(c.tri);
    if (reg.type == FeatureType::kFace && n.squaredNorm() > 0.0) {
      // Distance along the normal is more accurate than |centre - Q| and two-sided: an open
      // blade can be touched from either side.
      const double s = (centre - mesh.corner(c.tri, 0)).dot(n);
      m.point = centre - s * n;
      m.normal = s >= 0.0 ? n : Vec3(-n);
      m.overlap = radius - std::abs(s);
    } else {
      const Vec3 d = centre - c.cp.point;
      const double dist = d.norm();
      m.point = c.cp.point;
      m.normal = dist > 0.0 ? Vec3(d / dist) : (n.squaredNorm() > 0.0 ? n : Vec3::UnitZ());
      m.overlap = radius - dist;
    }
    if (!(m.overlap > 0.0)) continue;

    // Merge with an earlier contact of this sphere at the same feature or point; the lower
    // feature dimension (face < edge < vertex) wins, then the lower triangle index.
    bool merged = false;
    for (std::size_t j = base; j < out.size() && !merged; ++j) {
      if (out[j].feature_key == m.feature_key || (out[j].point - m.point).squaredNorm() <= tol2) {
        if (m.type < out[j].type) out[j] = m;
        merged = true;
      }
    }
    if (!merged) out.push_back(m);
  }
}

std::vector<MeshContact> sphere_mesh_contacts(const TriangleMesh& mesh, const MeshTopology& topo,
                                              const Vec3& centre, double radius,
                                              const std::vector<Index>& candidates) {
  std::vector<MeshContact> out;
  sphere_mesh_contacts(mesh, topo, centre, radius, candidates.data(), candidates.size(), out);
  return out;
}

}  // namespace terron
