// The contact interface of eq. 3, in one place for every kind of contact:
// the interface area A_int and the normal stiffness k_n = k_coef A_int / D_eq
// (docs/model.md). A particle pair: A_int = pi min(r_a, r_b)^2,
// D_eq = r_a + r_b; a particle on a wall or a tool: A_int = pi r^2, D_eq = r.
// The constant model ignores the geometry: k_n = k_coef. k_s = ks_ratio k_n and
// the damping (law.hpp) follow from these. The expressions keep the operation
// order of the force kernels, so every caller gets the very bits the forces use.
#pragma once
#include <algorithm>
#include <cmath>

#include "contact/interface.hpp"
#include "contact/material.hpp"

namespace terron {

inline double pair_interface_area(double ri, double rj) {
  const double rmin = std::min(ri, rj);
  return M_PI * rmin * rmin;
}

inline double pair_normal_stiffness(const PairConstants& pc, NormalModel normal, double ri,
                                    double rj) {
  return normal == NormalModel::hentz ? pc.k_coef * pair_interface_area(ri, rj) / (ri + rj)
                                      : pc.k_coef;
}

inline double surface_interface_area(double r) { return M_PI * r * r; }

inline double surface_normal_stiffness(const PairConstants& pc, NormalModel normal, double r) {
  return normal == NormalModel::hentz ? pc.k_coef * M_PI * r : pc.k_coef;
}

}  // namespace terron
