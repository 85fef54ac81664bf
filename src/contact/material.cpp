#include "contact/material.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "contact/registry.hpp"

namespace terron {

double hentz_normal_factor(double nu, const HentzConstants& h) {
  return (1.0 + h.alpha) / (h.beta * (1.0 + nu) + h.gamma * (1.0 - h.alpha * nu));
}

double hentz_shear_ratio(double nu, const HentzConstants& h) {
  return (1.0 - h.alpha * nu) / (1.0 + nu);
}

MaterialProblem check_material(const Material& m) {
  // The ranges are the registry's, so that every file kind refuses a value
  // with the same words (and --list-models prints what is checked here).
  for (const MaterialField& f : material_fields())
    if (!std::isfinite(m.*f.member))
      return {f.key, "must be a finite number; allowed: " + allowed_range(f)};
  for (const MaterialField& f : material_fields()) {
    const double v = m.*f.member;
    if (in_range(f, v)) continue;
    std::string why;
    if (f.member == &Material::poisson_ratio && v > 0) {
      // Why the bound is there: the shear stiffness would not be positive.
      std::ostringstream os;
      os << "makes k_s = k_n (1 - 2.65 nu)/(1 + nu) = " << hentz_shear_ratio(v) << " k_n, not > 0 "
         << "(eq. 5); ";
      why = os.str();
    }
    return {f.key, why + "allowed: " + allowed_range(f)};
  }
  // A bond that softens to zero within its elastic displacement would snap back (its
  // softening line steeper than its unloading): the law then breaks it at the peak, which
  // 0 says; a value in (0, 1] would be taken as softening and silently be brittle.
  // (Every reader names the key and the value before this.)
  if (m.bond_softening > 0.0 && m.bond_softening <= 1.0)
    return {"bond_softening",
            "would soften within the bond's elastic displacement; allowed: 0 (breaks at its "
            "peak) or lambda > 1"};
  return {};
}

static double harmonic(double a, double b) { return 2.0 * a * b / (a + b); }
static double tan_deg(double deg) { return std::tan(deg * M_PI / 180.0); }

static void set_stiffness(PairConstants& c, double E_ab, double nu, double kn_a, double kn_b,
                          double ratio_a, double ratio_b, NormalModel nm, const HentzConstants& h) {
  if (nm == NormalModel::hentz) {
    c.k_coef = E_ab * hentz_normal_factor(nu, h);
    c.ks_ratio = hentz_shear_ratio(nu, h);
  } else {
    c.k_coef = harmonic(kn_a, kn_b);
    const double ra = ratio_a > 0 ? ratio_a : hentz_shear_ratio(nu, h);
    const double rb = ratio_b > 0 ? ratio_b : hentz_shear_ratio(nu, h);
    c.ks_ratio = 0.5 * (ra + rb);
  }
}

PairConstants particle_pair_constants(const Material& a, const Material& b, NormalModel nm,
                                      const HentzConstants& h) {
  PairConstants c;
  const double nu = 0.5 * (a.poisson_ratio + b.poisson_ratio);
  set_stiffness(c, harmonic(a.youngs_modulus, b.youngs_modulus), nu, a.stiffness_normal,
                b.stiffness_normal, a.stiffness_ratio, b.stiffness_ratio, nm, h);
  c.beta_n = 0.5 * (a.damping_normal + b.damping_normal);
  c.beta_s = 0.5 * (a.damping_tangential + b.damping_tangential);
  // The weaker surface limits friction and cohesion of a mixed contact.
  c.tan_phi = std::min(tan_deg(a.friction_angle_deg), tan_deg(b.friction_angle_deg));
  c.cohesion = std::min(a.cohesion, b.cohesion);
  c.tensile = std::min(a.tensile_strength, b.tensile_strength);
  // The more brittle of two materials breaks their bond first.
  c.softening = std::min(a.bond_softening, b.bond_softening);
  c.rolling = 0.5 * (a.rolling_friction + b.rolling_friction);
  return c;
}

PairConstants particle_wall_constants(const Material& p, const Material& wall, NormalModel nm,
                                      const HentzConstants& h) {
  PairConstants c;
  // A wall with a constant stiffness of 0 takes the particle's (a rigid wall
  // in series with a particle spring would otherwise halve it).
  const double kn_wall = wall.stiffness_normal > 0 ? wall.stiffness_normal : p.stiffness_normal;
  set_stiffness(c, harmonic(p.youngs_modulus, wall.youngs_modulus), p.poisson_ratio,
                p.stiffness_normal, kn_wall, p.stiffness_ratio, p.stiffness_ratio, nm, h);
  c.beta_n = p.damping_normal;
  c.beta_s = p.damping_tangential;
  c.tan_phi = tan_deg(wall.friction_angle_deg);
  c.cohesion = wall.cohesion;
  c.tensile = 0.0;
  c.rolling = p.rolling_friction;
  return c;
}

}  // namespace terron
