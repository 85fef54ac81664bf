// The frictional-cohesive contact law of the paper, with the
// corrections of docs/model.md. One law serves particle-particle and
// particle-wall contacts. Units: SI (N, m, s, Pa).
//
//   normal (eq. 2, as a total force):   F_n = k_n (u_n - u_0) + eta_n du_n/dt
//     k_n = E_ab A_int/D_eq (1+a)/(b(1+nu) + g(1 - a nu))      eq. (3) corrected
//     A_int = pi min(r_a,r_b)^2, D_eq = r_a + r_b  (wall: pi r^2, r)
//   tangential (eq. 4, incremental):    F_s <- R F_s - k_s v_s dt ;  F_t = F_s - eta_s v_s
//     k_s = k_n (1 - a nu)/(1 + nu)                              eq. (5)
//     R rotates the spring into the current tangent plane (tilt of n and the
//     mean spin of the pair about n) keeping its magnitude (objectivity).
//   damping (eq. 6 corrected):          eta_i = 2 beta_i sqrt(k_i m_a m_b/(m_a+m_b))
//   Mohr-Coulomb cap (eq. 1):           |F_t| <= F_n tan(phi_mu) + c_mu A_int
//     c_mu is a stress (docs/model.md). The cap bounds the whole tangential force, so
//     friction never exceeds Coulomb's limit; on sliding the spring is reset
//     to the capped force (Cundall).
//   cohesion "contact": c_mu A_int in the cap of every touching contact (the
//     paper read literally, no tension).
//   cohesion "bond": bonded pairs also carry tension up to t A_int and shear
//     up to F_n tan(phi_mu) + c_mu A_int; exceeding either breaks the bond
//     irreversibly; a broken pair is purely frictional.
//   softening bond (bond_softening lambda > 1): past its peak a bond does not
//     break but yields, and its strength (t and c_mu together) falls linearly with
//     the plastic opening or slip, to zero after lambda times the elastic opening
//     at the peak (t A_int/k_n; in shear c_mu A_int/k_s); its fracture energy is
//     lambda times the elastic energy at the peak. Each step is the consistent
//     return onto the softened cap, so a monotonic path dissipates exactly
//     t A_int u_s/2 whatever the step (tests/test_bond_softening.cpp). Why: a bond that
//     breaks at its peak makes a brittle soil (BENCHMARKS.md, the depth row).
//   rolling "constant": M_r = -mu_r R_eff |F_n| w_roll/|w_roll|, R_eff = r_a r_b/(r_a + r_b).
#pragma once
#include <cmath>

#include "contact/contact_model.hpp"
#include "core/types.hpp"

namespace terron {

// Pair-history flag bits.
enum : std::uint8_t { kTouching = 1, kBonded = 2 };

// Everything the law needs about one contact this step.
struct ContactInput {
  Vec3 n;         // unit normal from i toward j (or the wall)
  double delta;   // overlap u_n [m], > 0 when touching
  Vec3 vc;        // velocity of i relative to j at the contact point [m/s]
  double spin_n;  // mean spin of the pair about n [rad/s] (twist of the tangent plane)
  Vec3 w_rel;     // w_i - w_j, for rolling resistance [rad/s]
  double kn;      // [N/m]
  double m_eff;   // [kg]
  double area;    // A_int [m^2]
  double r_eff;   // rolling lever [m]
};

// Where a softening bond keeps its state; the law updates both while it yields.
struct BondYield {
  double* delta0;  // rest overlap: moves with the plastic opening [m]
  double* damage;  // lost fraction of the bond's strength, 0 (intact) to 1 (broken)
};

struct ContactOutput {
  Vec3 force;             // on i [N]
  Vec3 torque_i_per_arm;  // (n x F_t): torque on i is a_i times this, on j a_j times this
  Vec3 rolling_torque;    // on i; j gets the opposite [N m]
  double fn_elastic;      // k_n (u_n - u_0), for the energy and the servo
};

// A softening bond pulled past its softened tensile strength: the consistent return onto the
// softening line, damage += excess / (t A_int (lambda - 1)), for which the spring's force
// after the step equals the strength that is left. Sets fn_el to it (a tension) and moves
// the rest overlap so that k_n (delta - delta0) = fn_el. False when no strength is left.
inline bool soften_in_tension(const ContactInput& in, const PairConstants& pc, double& fn_el,
                              BondYield y) {
  const double peak = pc.tensile * in.area;
  if (!(peak > 0.0)) return false;
  const double excess = -fn_el - (1.0 - *y.damage) * peak;
  const double damage = *y.damage + excess / (peak * (pc.softening - 1.0));
  if (damage >= 1.0) return false;
  *y.damage = damage;
  fn_el = -(1.0 - damage) * peak;
  *y.delta0 = in.delta - fn_el / in.kn;
  return true;
}

// The same in shear: a tangential force ft above the softened cap (the bond's cohesion
// c_mu A_int being `cohesive`) softens it by (ft - cap) / (c_mu A_int (lambda - 1)).
inline bool soften_in_shear(double ft, double cap, double cohesive, double softening, BondYield y) {
  if (!(cohesive > 0.0)) return false;
  const double damage = *y.damage + (ft - cap) / (cohesive * (softening - 1.0));
  if (damage >= 1.0) return false;
  *y.damage = damage;
  return true;
}

// Returns false when the pair does not interact this step (not touching and
// not bonded); the caller then clears the history.
// Always inlined into its kernels (1.1-1.3x on the pair forces, BENCHMARKS.md):
// with contraction off (CMakeLists.txt) that leaves every bit as it was.
template <DampingModel D, TangentialModel T, CohesionModel C, RollingModel R>
inline __attribute__((always_inline)) bool evaluate_contact(const ContactInput& in,
                                                            const PairConstants& pc, double dt,
                                                            Vec3& shear, std::uint8_t& flags,
                                                            double delta0, ContactOutput& out,
                                                            BondYield yield = {nullptr, nullptr}) {
  bool bonded = (C == CohesionModel::bond) && (flags & kBonded);
  if (in.delta <= 0.0 && !bonded) return false;
  const double ks = pc.ks_ratio * in.kn;
  const double vn = in.vc.dot(in.n);  // rate of overlap
  const bool softens = C == CohesionModel::bond && bonded && yield.damage && pc.softening > 1.0;
  const double strength = softens ? 1.0 - *yield.damage : 1.0;  // left of the bond's strength
  double fn_el = in.kn * (in.delta - (bonded ? delta0 : 0.0));
  if (C == CohesionModel::bond && bonded && -fn_el > strength * pc.tensile * in.area) {
    if (softens && soften_in_tension(in, pc, fn_el, yield)) {
      // fn_el is now the softened tensile strength; the bond holds
    } else {
      bonded = false;  // tensile failure
      flags &= ~kBonded;
      if (in.delta <= 0.0) return false;
      fn_el = in.kn * in.delta;
    }
  }
  double fn_damp = 0.0;
  double eta_s = 0.0;
  if (D == DampingModel::viscous) {
    fn_damp = 2.0 * pc.beta_n * std::sqrt(in.kn * in.m_eff) * vn;
    eta_s = 2.0 * pc.beta_s * std::sqrt(ks * in.m_eff);
  }
  Vec3 ft = Vec3::Zero();
  if (T == TangentialModel::history) {
    const Vec3 vt = in.vc - vn * in.n;
    // Rotate the stored spring into the current tangent plane, keeping |F_s|.
    const double old2 = shear.squaredNorm();
    if (old2 > 0.0) {
      Vec3 s = shear - shear.dot(in.n) * in.n;
      const double theta = in.spin_n * dt;
      s += theta * in.n.cross(s);
      const double new2 = s.squaredNorm();
      // A branch, not a conditional expression: that one built its Vec3 on the stack.
      if (new2 > 0.0)
        shear = s * std::sqrt(old2 / new2);
      else
        shear.setZero();
    }
    shear -= ks * dt * vt;
    ft = shear - eta_s * vt;
    const double cohesive = (C == CohesionModel::contact || bonded) ? pc.cohesion * in.area : 0.0;
    const double left = softens ? 1.0 - *yield.damage : 1.0;  // tension may have softened it
    double cap = (bonded ? fn_el : std::max(fn_el, 0.0)) * pc.tan_phi + left * cohesive;
    const double ft2 = ft.squaredNorm();
    if (ft2 > cap * cap || cap < 0.0) {
      if (softens && cap >= 0.0 &&
          soften_in_shear(std::sqrt(ft2), cap, cohesive, pc.softening, yield)) {
        cap = fn_el * pc.tan_phi + (1.0 - *yield.damage) * cohesive;  // the softened cap
      } else if (bonded) {
        // shear failure of the bond
        bonded = false;
        flags &= ~kBonded;
        if (in.delta <= 0.0) {
          shear.setZero();
          return false;
        }
        fn_el = in.kn * in.delta;
        cap = std::max(fn_el, 0.0) * pc.tan_phi;
      }
      if (ft2 > cap * cap) {
        ft *= cap / std::sqrt(ft2);
        shear = ft;
      }
    }
  }
  out.fn_elastic = fn_el;
  out.force = -(fn_el + fn_damp) * in.n + ft;
  out.torque_i_per_arm = in.n.cross(ft);
  out.rolling_torque.setZero();
  if (R == RollingModel::constant) {
    const Vec3 wr = in.w_rel - in.w_rel.dot(in.n) * in.n;
    const double wn = wr.norm();
    if (wn > 1e-12) out.rolling_torque = -(pc.rolling * in.r_eff * std::abs(fn_el) / wn) * wr;
  }
  return true;
}

}  // namespace terron
