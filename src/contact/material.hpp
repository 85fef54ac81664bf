// Material properties as a scenario gives them, and the per-material-pair
// constants the contact law needs, computed once per run (YADE's split of
// parameters from law). Units SI; angles are stored as tan(phi).
#pragma once
#include <string>
#include <vector>

namespace terron {

struct Material {
  std::string name;
  double density = 2650.0;           // kg/m^3
  double youngs_modulus = 53.9e6;    // Pa, E in Liao/Hentz eq. (3)
  double poisson_ratio = 0.28;       // -, nu
  double friction_angle_deg = 30.0;  // phi_mu (for a wall: particle-wall friction, delta)
  double cohesion = 0.0;             // Pa, c_mu (for a wall: adhesion c_a), force cap c*A_int
  double tensile_strength = 0.0;     // Pa, bond tensile strength, force t*A_int
  double bond_softening = 0.0;       // lambda: > 1 a bond softens to zero over lambda x its
                                     // elastic displacement at peak; 0 breaks at the peak
  double damping_normal = 0.0;       // beta_n, fraction of critical (eq. 6 corrected)
  double damping_tangential = 0.0;   // beta_s
  double rolling_friction = 0.0;     // mu_r, dimensionless rolling resistance coefficient
  double stiffness_normal = 0.0;     // N/m, only for the "constant" normal model
  double stiffness_ratio = 0.0;      // k_s/k_n for the "constant" model (0: from nu, eq. 5)
};

// The first property of a material that no run can use, as the key a file
// names it by and what is allowed; key is empty when the material is valid.
// The ranges are the registry's (contact/registry.hpp, material_fields), and
// every reader goes through io/material_io.hpp, so that a soil is checked the
// same way, in the same words, wherever it comes from.
struct MaterialProblem {
  std::string key, what;
  explicit operator bool() const { return !key.empty(); }
};
MaterialProblem check_material(const Material& m);

// Liao/Hentz dimensionless parameters (Hentz, Donze, Daudeville 2004).
struct HentzConstants {
  double alpha = 2.65;
  double beta = 0.65;
  double gamma = 1.0;
};

// Eq. (3) as corrected in docs/model.md: (1+a)/(b(1+nu) + g(1 - a nu)).
double hentz_normal_factor(double nu, const HentzConstants& h = {});
// Eq. (5): k_s/k_n = (1 - a nu)/(1 + nu). Negative for nu >= 1/a.
double hentz_shear_ratio(double nu, const HentzConstants& h = {});

// What the inner loop reads for one material pair.
//   k_n = k_coef * A_int / D_eq with A_int = pi min(r)^2, D_eq = r_a + r_b
//   (wall: A_int = pi r^2, D_eq = r); for the constant model k_n = k_coef.
struct PairConstants {
  double k_coef = 0;    // E_ab * (eq. 3 factor) [Pa], or k_n [N/m] for the constant model
  double ks_ratio = 0;  // k_s / k_n
  double beta_n = 0;    // fraction of critical damping, normal
  double beta_s = 0;    // fraction of critical damping, tangential
  double tan_phi = 0;   // tan(micro-friction angle)
  double cohesion = 0;  // Pa, times A_int gives the cohesive part of the shear cap
  double tensile = 0;   // Pa, times A_int gives the bond's tensile strength
  double softening = 0;  // lambda of a softening bond (contact/law.hpp); <= 1: brittle
  double rolling = 0;   // mu_r
};

enum class NormalModel { hentz, constant };

PairConstants particle_pair_constants(const Material& a, const Material& b, NormalModel nm,
                                      const HentzConstants& h);
// The wall material describes the interface (soil-metal friction and adhesion);
// damping comes from the particle's material.
PairConstants particle_wall_constants(const Material& particle, const Material& wall,
                                      NormalModel nm, const HentzConstants& h);

}  // namespace terron
