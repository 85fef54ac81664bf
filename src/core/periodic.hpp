// One periodic axis: what leaves the box at hi comes back at lo, and a pair's
// branch vector is its nearest image. Tillage uses it across the bin (y) so
// that a wide blade cuts a slice of an endless bed: the plane-strain setting
// of the 2-D wedge model without the side walls' own boundary.
#pragma once
#include <cmath>

#include "core/types.hpp"

namespace terron {

struct PeriodicAxis {
  int axis = -1;  // 0, 1, 2 for x, y, z; -1: none
  double lo = 0.0, hi = 0.0;

  bool on() const { return axis >= 0; }
  double length() const { return hi - lo; }
  // The nearest image of a difference vector, in place; exact only while
  // |d| < length / 2, which the neighbour list guarantees by refusing shorter
  // periods. Hot loops test on() once and call this only when it holds (a
  // Vec3 passed through a function by value cost the pair kernel 19 %).
  void fold(Vec3& d) const {
    const double L = hi - lo;
    d[axis] -= L * std::round(d[axis] / L);
  }
  Vec3 nearest(const Vec3& d) const {
    Vec3 r = d;
    if (axis >= 0) fold(r);
    return r;
  }
  // Brings a position back into [lo, hi) after a step (moves are far below L).
  void wrap(Vec3& x) const {
    if (axis < 0) return;
    const double L = hi - lo;
    if (x[axis] >= hi)
      x[axis] -= L;
    else if (x[axis] < lo)
      x[axis] += L;
  }
};

}  // namespace terron
