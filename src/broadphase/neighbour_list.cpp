#include "broadphase/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace terron {

namespace {

struct Grid {
  Vec3 lo;
  double h = 1;
  int nx = 1, ny = 1, nz = 1;
  std::vector<Index> start;  // CSR over cells
  std::vector<Index> items;

  int clampi(double v, int n) const { return std::min(std::max(int(v), 0), n - 1); }
  std::size_t cell_of(const Vec3& x) const {
    const int cx = clampi((x.x() - lo.x()) / h, nx);
    const int cy = clampi((x.y() - lo.y()) / h, ny);
    const int cz = clampi((x.z() - lo.z()) / h, nz);
    return (std::size_t(cz) * ny + cy) * nx + cx;
  }
};

Grid make_grid(const ParticleStore& p, double cutoff) {
  Grid g;
  Vec3 lo = p.x[0], hi = p.x[0];
  for (const auto& x : p.x) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  g.lo = lo;
  g.h = cutoff;
  // A sparse cloud (one particle flown far away) must not allocate a huge grid.
  for (;;) {
    const Vec3 ext = (hi - lo) / g.h;
    g.nx = int(ext.x()) + 1;
    g.ny = int(ext.y()) + 1;
    g.nz = int(ext.z()) + 1;
    if (double(g.nx) * g.ny * g.nz <= 8.0 * p.size() + 64) break;
    g.h *= 1.5;
  }
  const std::size_t ncell = std::size_t(g.nx) * g.ny * g.nz;
  g.start.assign(ncell + 1, 0);
  std::vector<std::size_t> cell(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    cell[i] = g.cell_of(p.x[i]);
    ++g.start[cell[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(p.size());
  std::vector<Index> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < p.size(); ++i) g.items[fill[cell[i]]++] = Index(i);
  return g;
}

}  // namespace

double NeighbourList::max_displacement(const std::vector<Vec3>& x) const {
  if (x_ref.size() != x.size()) return INFINITY;
  double m2 = 0.0;
#pragma omp parallel for reduction(max : m2) schedule(static) if (x.size() > kParallelMin)
  for (std::size_t i = 0; i < x.size(); ++i) m2 = std::max(m2, (x[i] - x_ref[i]).squaredNorm());
  return std::sqrt(m2);
}

std::vector<Index> NeighbourList::spatial_order(const ParticleStore& p) const {
  std::vector<Index> order(p.size());
  if (p.size() == 0) return order;
  const Grid g = make_grid(p, 2.0 * p.max_radius() + skin);
  std::copy(g.items.begin(), g.items.end(), order.begin());
  return order;
}

void NeighbourList::build(const ParticleStore& p, const std::vector<Index>& prev_of_new) {
  const std::size_t n = p.size();
  // Old list as rows keyed by the old lower index, to find each pair's history.
  const std::size_t old_n = x_ref.size();
  std::vector<Index> old_row(old_n + 1, 0);
  for (Index a : pi) ++old_row[a + 1];
  for (std::size_t a = 0; a < old_n; ++a) old_row[a + 1] += old_row[a];
  // pi is sorted because build() emits pairs row by row.

  std::vector<Index> new_pi, new_pj;
  if (n > 0) {
    const double cutoff = 2.0 * p.max_radius() + skin;
    const Grid g = make_grid(p, cutoff);
    new_pi.reserve(n * 8);
    new_pj.reserve(n * 8);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& xi = p.x[i];
      const int cx = g.clampi((xi.x() - g.lo.x()) / g.h, g.nx);
      const int cy = g.clampi((xi.y() - g.lo.y()) / g.h, g.ny);
      const int cz = g.clampi((xi.z() - g.lo.z()) / g.h, g.nz);
      for (int dz = -1; dz <= 1; ++dz) {
        const int z = cz + dz;
        if (z < 0 || z >= g.nz) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const int y = cy + dy;
          if (y < 0 || y >= g.ny) continue;
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = cx + dx;
            if (x < 0 || x >= g.nx) continue;
            const std::size_t c = (std::size_t(z) * g.ny + y) * g.nx + x;
            for (Index k = g.start[c]; k < g.start[c + 1]; ++k) {
              const Index j = g.items[k];
              if (j <= Index(i)) continue;
              const double reach = p.r[i] + p.r[j] + skin;
              if ((p.x[j] - xi).squaredNorm() < reach * reach) {
                new_pi.push_back(Index(i));
                new_pj.push_back(j);
              }
            }
          }
        }
      }
      // Sort this row by j: a fixed order independent of the grid's shape.
      const std::size_t row_begin = new_pj.size() - [&] {
        std::size_t c = 0;
        for (std::size_t k = new_pi.size(); k > 0 && new_pi[k - 1] == Index(i); --k) ++c;
        return c;
      }();
      std::sort(new_pj.begin() + row_begin, new_pj.end());
    }
  }

  PairHistory h;
  h.resize(new_pi.size());
  std::size_t carried_bonds = 0;
  for (std::size_t k = 0; k < new_pi.size(); ++k) {
    const Index a = prev_of_new.empty() ? new_pi[k] : prev_of_new[new_pi[k]];
    const Index b = prev_of_new.empty() ? new_pj[k] : prev_of_new[new_pj[k]];
    if (a < 0 || b < 0 || std::size_t(std::max(a, b)) >= old_n) continue;
    const Index lo = std::min(a, b), hi = std::max(a, b);
    for (Index q = old_row[lo]; q < old_row[lo + 1]; ++q) {
      if (pj[q] != hi) continue;
      // The spring is the force on the lower index; a swapped pair flips it.
      h.shear[k] = (a < b) ? history.shear[q] : Vec3(-history.shear[q]);
      h.flags[k] = history.flags[q];
      h.delta0[k] = history.delta0[q];
      if (h.flags[k] & 2) ++carried_bonds;
      break;
    }
  }
  std::size_t old_bonds = 0;
  for (auto f : history.flags) old_bonds += (f & 2) ? 1 : 0;
  // Bonds whose particles were removed are not "lost to stretch": count only
  // pairs whose both ends still exist.
  if (!pi.empty()) {
    std::vector<char> alive(old_n, 0);
    for (std::size_t k = 0; k < n; ++k) {
      const Index a = prev_of_new.empty() ? Index(k) : prev_of_new[k];
      if (a >= 0 && std::size_t(a) < old_n) alive[a] = 1;
    }
    std::size_t alive_bonds = 0;
    for (std::size_t q = 0; q < pi.size(); ++q)
      if ((history.flags[q] & 2) && alive[pi[q]] && alive[pj[q]]) ++alive_bonds;
    bonds_lost_to_stretch += alive_bonds - std::min(alive_bonds, carried_bonds);
  }
  (void)old_bonds;
  pi.swap(new_pi);
  pj.swap(new_pj);
  history = std::move(h);
  x_ref = p.x;
  ++builds;
}

std::vector<std::pair<Index, Index>> brute_force_pairs(const ParticleStore& p, double skin) {
  std::vector<std::pair<Index, Index>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double reach = p.r[i] + p.r[j] + skin;
      if ((p.x[j] - p.x[i]).squaredNorm() < reach * reach) out.emplace_back(Index(i), Index(j));
    }
  return out;
}

}  // namespace terron
