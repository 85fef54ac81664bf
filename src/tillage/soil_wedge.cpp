// McKyes' soil failure wedge and the classical passive limits; equations in soil_wedge.hpp.
#include "tillage/soil_wedge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace terron {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;
// g turning gamma back into a density for the inertial term gamma v^2 / g = rho v^2 [m/s^2].
constexpr double kGravity = 9.81;

std::string number(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

[[noreturn]] void refuse(const std::string& what, double value, const std::string& range) {
  throw std::invalid_argument("soil wedge: " + what + " = " + number(value) +
                              " is outside the allowed range " + range);
}

// Each test is written as !(inside) so that NaN is refused as well.
void check_positive(const char* name, double v) {
  if (!(v > 0.0 && std::isfinite(v))) refuse(name, v, "(0, inf)");
}
void check_non_negative(const char* name, double v) {
  if (!(v >= 0.0 && std::isfinite(v))) refuse(name, v, "[0, inf)");
}
void check_friction_angle(const char* name, double deg, double upper) {
  if (!(deg >= 0.0 && deg < upper)) refuse(name, deg, "[0, " + number(upper) + ")");
}
void check_rake(double deg, double upper, bool upper_included) {
  const bool inside = deg > 0.0 && (upper_included ? deg <= upper : deg < upper);
  if (!inside) refuse("rake_angle_deg", deg, "(0, " + number(upper) + (upper_included ? "]" : ")"));
}

void check_inputs(const SoilProperties& s, const BladeGeometry& b, double travel_speed,
                  bool narrow) {
  check_positive("depth [m]", b.depth);
  check_positive("width [m]", b.width);
  check_non_negative("unit_weight [N/m^3]", s.unit_weight);
  check_non_negative("cohesion [Pa]", s.cohesion);
  check_non_negative("adhesion [Pa]", s.adhesion);
  check_non_negative("surcharge [Pa]", s.surcharge);
  check_non_negative("travel_speed [m/s]", travel_speed);
  check_friction_angle("friction_angle_deg", s.friction_angle_deg, 60.0);
  check_friction_angle("soil_metal_friction_deg", s.soil_metal_friction_deg, 90.0);
  // The crescent construction measures rho' from a centre behind the tip: alpha <= 90 only.
  check_rake(b.rake_angle_deg, narrow ? 90.0 : 180.0, narrow);
  // With alpha + delta + phi >= 180 the blade force would have to pass beyond the rupture
  // plane's reaction cone for every beta: no passive wedge, the equilibrium has no solution.
  const double sum = b.rake_angle_deg + s.soil_metal_friction_deg + s.friction_angle_deg;
  if (!(sum < 180.0)) {
    refuse("rake_angle_deg + soil_metal_friction_deg + friction_angle_deg", sum, "(0, 180)");
  }
}

struct Factors {
  double n_gamma, n_c, n_ca, n_q, n_a, crescent;  // crescent = rho' [rad], 0 for a wide blade
};

// The N factors of soil_wedge.hpp at failure angle beta (radians); width > 0 adds the side
// crescents of a narrow tine of that width, width = 0 is the 2-D blade.
Factors factors_at(double alpha, double delta, double phi, double beta, double depth,
                   double width) {
  const double s = std::sin(alpha + delta + beta + phi);
  const double cot_sum = 1.0 / std::tan(alpha) + 1.0 / std::tan(beta);  // r / d
  double side_weight = 1.0;                                             // [1 + 2r/(3w) sin rho']
  double side_area = 1.0;                                               // [1 + r/w sin rho']
  double crescent = 0.0;
  if (width > 0.0) {
    const double r = depth * cot_sum;
    crescent = std::acos(std::clamp(1.0 / std::tan(alpha) / cot_sum, -1.0, 1.0));
    side_weight += 2.0 * r / (3.0 * width) * std::sin(crescent);
    side_area += r / width * std::sin(crescent);
  }
  Factors f;
  f.n_gamma = cot_sum * std::sin(beta + phi) / (2.0 * s) * side_weight;
  f.n_c = std::cos(phi) / (std::sin(beta) * s) * side_area;
  f.n_ca = -std::cos(alpha + beta + phi) / (std::sin(alpha) * s);
  f.n_q = cot_sum * std::sin(beta + phi) / s * side_area;
  f.n_a = std::sin(alpha) * std::cos(phi) / (std::sin(alpha + beta) * s) * side_area;
  f.crescent = crescent;
  return f;
}

// P per unit width [N/m] for the given factors.
double force_per_width(const Factors& f, const SoilProperties& s, double d, double rho_v2) {
  return s.unit_weight * d * d * f.n_gamma + s.cohesion * d * f.n_c + s.adhesion * d * f.n_ca +
         s.surcharge * d * f.n_q + rho_v2 * d * f.n_a;
}

WedgeResult solve_wedge(const SoilProperties& soil, const BladeGeometry& blade, double travel_speed,
                        bool narrow) {
  check_inputs(soil, blade, travel_speed, narrow);
  const double alpha = blade.rake_angle_deg * kRad;
  const double delta = soil.soil_metal_friction_deg * kRad;
  const double phi = soil.friction_angle_deg * kRad;
  const double d = blade.depth;
  const double side_width = narrow ? blade.width : 0.0;
  const double rho_v2 = soil.unit_weight / kGravity * travel_speed * travel_speed;
  auto force = [&](double beta) {
    return force_per_width(factors_at(alpha, delta, phi, beta, d, side_width), soil, d, rho_v2);
  };

  // P -> +inf as beta -> 0 (weight, cohesion) and as S -> 0 at beta -> 180 - alpha - delta - phi;
  // beyond 90 deg the rupture plane would lean back over the tip, not a passive mechanism.
  const double beta_max = std::min(0.5 * kPi, kPi - alpha - delta - phi);
  // Coarse scan first, so golden section starts in the basin of the global minimum.
  constexpr int kScan = 2000;
  int best = 1;
  double best_force = std::numeric_limits<double>::infinity();
  for (int i = 1; i < kScan; ++i) {
    const double f = force(beta_max * i / kScan);
    if (f < best_force) {
      best_force = f;
      best = i;
    }
  }
  double lo = beta_max * (best - 1) / kScan;
  double hi = beta_max * (best + 1) / kScan;
  const double inv_phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - inv_phi * (hi - lo), x2 = lo + inv_phi * (hi - lo);
  double f1 = force(x1), f2 = force(x2);
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - inv_phi * (hi - lo), f1 = force(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + inv_phi * (hi - lo), f2 = force(x2);
    }
  }
  const double beta = f1 < f2 ? x1 : x2;

  const Factors f = factors_at(alpha, delta, phi, beta, d, side_width);
  const double w = blade.width;
  const double p = w * force_per_width(f, soil, d, rho_v2);
  const double ca = soil.adhesion * d / std::sin(alpha) * w;  // adhesion force on the face [N]
  WedgeResult r;
  r.draft = p * std::sin(alpha + delta) + ca * std::cos(alpha);
  r.vertical = p * std::cos(alpha + delta) - ca * std::sin(alpha);
  r.force_total = p;
  r.failure_angle_deg = beta / kRad;
  r.N_gamma = f.n_gamma;
  r.N_c = f.n_c;
  r.N_ca = f.n_ca;
  r.N_q = f.n_q;
  r.N_a = f.n_a;
  r.rupture_distance = d * (1.0 / std::tan(alpha) + 1.0 / std::tan(beta));
  r.crescent_angle_deg = f.crescent / kRad;
  return r;
}

}  // namespace

WedgeResult wide_blade_draft(const SoilProperties& soil, const BladeGeometry& blade,
                             double travel_speed) {
  return solve_wedge(soil, blade, travel_speed, false);
}

WedgeResult narrow_tine_draft(const SoilProperties& soil, const BladeGeometry& tine,
                              double travel_speed) {
  return solve_wedge(soil, tine, travel_speed, true);
}

double rankine_passive_coefficient(double friction_angle_deg) {
  check_friction_angle("friction_angle_deg", friction_angle_deg, 60.0);
  const double t = std::tan((45.0 + 0.5 * friction_angle_deg) * kRad);
  return t * t;
}

double rankine_passive_force_per_width(const SoilProperties& soil, double depth) {
  check_positive("depth [m]", depth);
  check_non_negative("unit_weight [N/m^3]", soil.unit_weight);
  check_non_negative("cohesion [Pa]", soil.cohesion);
  check_non_negative("surcharge [Pa]", soil.surcharge);
  const double kp = rankine_passive_coefficient(soil.friction_angle_deg);
  // sigma_h(z) = K_p (gamma z + q) + 2 c sqrt(K_p), integrated over 0 < z < d.
  return 0.5 * soil.unit_weight * depth * depth * kp + 2.0 * soil.cohesion * depth * std::sqrt(kp) +
         soil.surcharge * depth * kp;
}

double coulomb_passive_coefficient(double friction_angle_deg, double wall_friction_deg,
                                   double rake_angle_deg) {
  check_friction_angle("friction_angle_deg", friction_angle_deg, 60.0);
  check_friction_angle("soil_metal_friction_deg", wall_friction_deg, 90.0);
  check_rake(rake_angle_deg, 180.0, false);
  const double phi = friction_angle_deg * kRad;
  const double delta = wall_friction_deg * kRad;
  const double theta = (90.0 - rake_angle_deg) * kRad;  // wall from the vertical, + leaning back
  const double ratio =
      std::sin(phi + delta) * std::sin(phi) / (std::cos(delta - theta) * std::cos(theta));
  // ratio >= 1 is the alpha + delta + phi >= 180 case of the wedge: no finite passive force.
  if (!(ratio < 1.0 && std::cos(delta - theta) > 0.0)) {
    refuse("rake_angle_deg + soil_metal_friction_deg + friction_angle_deg",
           rake_angle_deg + wall_friction_deg + friction_angle_deg, "(0, 180)");
  }
  const double root = 1.0 - std::sqrt(ratio);
  const double c = std::cos(phi + theta);
  return c * c / (std::cos(theta) * std::cos(theta) * std::cos(delta - theta) * root * root);
}

}  // namespace terron
