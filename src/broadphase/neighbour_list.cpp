#include "broadphase/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "core/parallel.hpp"

namespace terron {

namespace {

struct Grid {
  Vec3 lo;
  double h[3] = {1, 1, 1};  // cell size per axis (the periodic one divides its period evenly)
  int n[3] = {1, 1, 1};
  int periodic_axis = -1;
  std::vector<Index> start;  // CSR over cells
  std::vector<Index> items;

  int cell_along(const Vec3& x, int a) const {
    return std::min(std::max(int((x[a] - lo[a]) / h[a]), 0), n[a] - 1);
  }
  std::size_t index(int cx, int cy, int cz) const {
    return (std::size_t(cz) * n[1] + cy) * n[0] + cx;
  }
  std::size_t cell_of(const Vec3& x) const {
    return index(cell_along(x, 0), cell_along(x, 1), cell_along(x, 2));
  }
  // The cells next to c along axis a (itself included), each once: a periodic
  // axis wraps, and with fewer than 3 cells its neighbours coincide.
  int neighbours(int c, int a, int out[3]) const {
    int k = 0;
    for (int d = -1; d <= 1; ++d) {
      int v = c + d;
      if (a == periodic_axis)
        v = (v % n[a] + n[a]) % n[a];
      else if (v < 0 || v >= n[a])
        continue;
      bool seen = false;
      for (int q = 0; q < k; ++q) seen = seen || out[q] == v;
      if (!seen) out[k++] = v;
    }
    return k;
  }
};

Grid make_grid(const ParticleStore& p, double cutoff, const PeriodicAxis& per) {
  Grid g;
  Vec3 lo = p.x[0], hi = p.x[0];
  for (const auto& x : p.x) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  if (per.on()) {
    lo[per.axis] = per.lo;
    hi[per.axis] = per.hi;
    g.periodic_axis = per.axis;
  }
  g.lo = lo;
  double h = cutoff;
  // A sparse cloud (one particle flown far away) must not allocate a huge grid.
  for (;;) {
    for (int a = 0; a < 3; ++a) {
      if (a == per.axis) {
        g.n[a] = std::max(1, int(per.length() / h));
        g.h[a] = per.length() / g.n[a];  // >= h: a cell still holds every neighbour
      } else {
        g.n[a] = int((hi[a] - lo[a]) / h) + 1;
        g.h[a] = h;
      }
    }
    if (double(g.n[0]) * g.n[1] * g.n[2] <= 8.0 * p.size() + 64) break;
    h *= 1.5;
  }
  const std::size_t ncell = std::size_t(g.n[0]) * g.n[1] * g.n[2];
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
  const PeriodicAxis per = periodic;
  const bool is_periodic = per.on();
  const double m2 = parallel_max(std::int64_t(x.size()), [&](std::int64_t i, double& m2) {
    Vec3 d = x[i] - x_ref[i];
    if (is_periodic) per.fold(d);
    m2 = std::max(m2, d.squaredNorm());
  });
  return std::sqrt(m2);
}

std::vector<Index> NeighbourList::spatial_order(const ParticleStore& p) const {
  std::vector<Index> order(p.size());
  if (p.size() == 0) return order;
  const Grid g = make_grid(p, 2.0 * p.max_radius() + skin, periodic);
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
    if (periodic.on() && periodic.length() <= 2.0 * cutoff)
      throw std::invalid_argument(
          "neighbour list: a period of " + std::to_string(periodic.length()) +
          " m is not more than twice the contact reach " + std::to_string(cutoff) +
          " m (two images of one pair would touch)");
    const Grid g = make_grid(p, cutoff, periodic);
    const bool is_periodic = periodic.on();
    new_pi.reserve(n * 8);
    new_pj.reserve(n * 8);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& xi = p.x[i];
      int nb[3][3], cnt[3];
      for (int a = 0; a < 3; ++a) cnt[a] = g.neighbours(g.cell_along(xi, a), a, nb[a]);
      for (int iz = 0; iz < cnt[2]; ++iz)
        for (int iy = 0; iy < cnt[1]; ++iy)
          for (int ix = 0; ix < cnt[0]; ++ix) {
            const std::size_t c = g.index(nb[0][ix], nb[1][iy], nb[2][iz]);
            for (Index k = g.start[c]; k < g.start[c + 1]; ++k) {
              const Index j = g.items[k];
              if (j <= Index(i)) continue;
              const double reach = p.r[i] + p.r[j] + skin;
              Vec3 d = p.x[j] - xi;
              if (is_periodic) periodic.fold(d);
              if (d.squaredNorm() < reach * reach) {
                new_pi.push_back(Index(i));
                new_pj.push_back(j);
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
      h.bond_damage[k] = history.bond_damage[q];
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

std::vector<std::pair<Index, Index>> brute_force_pairs(const ParticleStore& p, double skin,
                                                       const PeriodicAxis& periodic) {
  std::vector<std::pair<Index, Index>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double reach = p.r[i] + p.r[j] + skin;
      if (periodic.nearest(p.x[j] - p.x[i]).squaredNorm() < reach * reach)
        out.emplace_back(Index(i), Index(j));
    }
  return out;
}

}  // namespace terron
