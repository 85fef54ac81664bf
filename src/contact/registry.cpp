#include "contact/registry.hpp"

#include <cmath>
#include <sstream>

namespace terron {

const std::vector<SubModel>& contact_registry() {
  static const std::vector<SubModel> table = {
      {"normal",
       "hentz",
       "linear spring, k_n = E_ab A_int/D_eq (1+a)/(b(1+nu)+g(1-a nu)) (Liao/Hentz, eq. 3 "
       "corrected); k_s = k_n (1-a nu)/(1+nu) (eq. 5)",
       {{"youngs_modulus", "Pa", "E"}, {"poisson_ratio", "-", "nu (k_s > 0 needs nu < 1/2.65)"}}},
      {"normal",
       "constant",
       "linear spring with a given stiffness",
       {{"stiffness_normal", "N/m", "k_n"},
        {"stiffness_ratio", "-", "k_s/k_n (0: from poisson_ratio, eq. 5)"}}},
      {"damping", "none", "no viscous damping", {}},
      {"damping",
       "viscous",
       "dashpots at a fraction of critical: eta_i = 2 beta_i sqrt(k_i m_eff) (eq. 6 corrected)",
       {{"damping_normal", "-", "beta_n"}, {"damping_tangential", "-", "beta_s"}}},
      {"tangential", "none", "no tangential force (frictionless)", {}},
      {"tangential",
       "history",
       "incremental spring kept in the current tangent plane, Mohr-Coulomb cap |F_t| <= F_n "
       "tan(phi_mu) + c_mu A_int (eq. 1, 4)",
       {{"friction_angle_deg", "deg", "phi_mu"}}},
      {"cohesion", "none", "no cohesion", {}},
      {"cohesion",
       "contact",
       "c_mu A_int added to the shear cap of every touching contact (the paper read literally)",
       {{"cohesion", "Pa", "c_mu, a stress (walls: adhesion c_a)"}}},
      {"cohesion",
       "bond",
       "bonds formed by a stage (form_bonds) carry tension up to t A_int and shear up to F_n "
       "tan(phi_mu) + c_mu A_int; broken irreversibly",
       {{"cohesion", "Pa", "c_mu, shear strength of a bond"},
        {"tensile_strength", "Pa", "t, tensile strength of a bond"},
        {"bond_softening", "-",
         "lambda: above 1 a bond past its peak softens linearly to zero over lambda times its "
         "elastic displacement at the peak (its fracture energy lambda times the elastic "
         "energy at the peak); 0 (the default) it breaks at the peak; 0 < lambda <= 1 refused"}}},
      {"rolling", "none", "no rolling resistance", {}},
      {"rolling",
       "constant",
       "constant torque M_r = mu_r R_eff |F_n| against the relative rolling",
       {{"rolling_friction", "-", "mu_r"}}},
  };
  return table;
}

const std::vector<MaterialField>& material_fields() {
  // k_s = k_n (1 - a nu)/(1 + nu) (eq. 5) is positive only below 1/a.
  static const double nu_max = 1.0 / HentzConstants{}.alpha;
  static const std::vector<MaterialField> table = {
      {"density", "kg/m^3", "rho", "grain density", &Material::density, 0.0, NAN, false, false},
      {"youngs_modulus", "Pa", "E", "contact Young's modulus", &Material::youngs_modulus, 0.0, NAN,
       false, false},
      {"poisson_ratio", "-", "nu", "Poisson's ratio, sets k_s/k_n (eq. 5)",
       &Material::poisson_ratio, -1.0, nu_max, false, false},
      {"friction_angle_deg", "deg", "angle",
       "micro friction angle phi_mu (walls, tools: soil-metal friction delta)",
       &Material::friction_angle_deg, 0.0, 90.0, true, false},
      {"cohesion", "Pa", "c", "c_mu, a stress times A_int (walls, tools: adhesion c_a)",
       &Material::cohesion, 0.0, NAN, true, false},
      {"tensile_strength", "Pa", "t", "bond tensile strength, times A_int",
       &Material::tensile_strength, 0.0, NAN, true, false},
      {"bond_softening", "-", "lambda",
       "softening of a bond past its peak, in units of its elastic displacement there (0: "
       "breaks at the peak; otherwise > 1)",
       &Material::bond_softening, 0.0, NAN, true, false},
      {"damping_normal", "-", "beta", "normal damping, a fraction of critical",
       &Material::damping_normal, 0.0, 1.0, true, false},
      {"damping_tangential", "-", "beta", "tangential damping, a fraction of critical",
       &Material::damping_tangential, 0.0, 1.0, true, false},
      {"rolling_friction", "-", "mu_r", "rolling resistance coefficient",
       &Material::rolling_friction, 0.0, NAN, true, false},
      {"stiffness_normal", "N/m", "k_n", "normal stiffness of the constant model",
       &Material::stiffness_normal, 0.0, NAN, true, false},
      {"stiffness_ratio", "-", "k_s/k_n", "of the constant model (0: from poisson_ratio)",
       &Material::stiffness_ratio, 0.0, NAN, true, false},
  };
  return table;
}

const MaterialField* material_field(const std::string& key) {
  for (const auto& f : material_fields())
    if (key == f.key) return &f;
  return nullptr;
}

bool in_range(const MaterialField& f, double v) {
  if (!std::isfinite(v)) return false;
  if (!std::isnan(f.min) && !(f.min_inclusive ? v >= f.min : v > f.min)) return false;
  if (!std::isnan(f.max) && !(f.max_inclusive ? v <= f.max : v < f.max)) return false;
  return true;
}

std::string allowed_range(const MaterialField& f) {
  std::ostringstream os;
  const bool lo = !std::isnan(f.min), hi = !std::isnan(f.max);
  if (lo && hi)
    os << f.min << (f.min_inclusive ? " <= " : " < ") << f.symbol
       << (f.max_inclusive ? " <= " : " < ") << f.max;
  else if (lo)
    os << f.symbol << (f.min_inclusive ? " >= " : " > ") << f.min;
  else if (hi)
    os << f.symbol << (f.max_inclusive ? " <= " : " < ") << f.max;
  if (std::string(f.unit) != "-") os << " " << f.unit;
  return os.str();
}

bool select_sub_model(ContactModel& m, const std::string& mode, const std::string& kw) {
  if (mode == "normal") {
    if (kw == "hentz") return m.normal = NormalModel::hentz, true;
    if (kw == "constant") return m.normal = NormalModel::constant, true;
  } else if (mode == "damping") {
    if (kw == "none") return m.damping = DampingModel::none, true;
    if (kw == "viscous") return m.damping = DampingModel::viscous, true;
  } else if (mode == "tangential") {
    if (kw == "none") return m.tangential = TangentialModel::none, true;
    if (kw == "history") return m.tangential = TangentialModel::history, true;
  } else if (mode == "cohesion") {
    if (kw == "none") return m.cohesion = CohesionModel::none, true;
    if (kw == "contact") return m.cohesion = CohesionModel::contact, true;
    if (kw == "bond") return m.cohesion = CohesionModel::bond, true;
  } else if (mode == "rolling") {
    if (kw == "none") return m.rolling = RollingModel::none, true;
    if (kw == "constant") return m.rolling = RollingModel::constant, true;
  }
  return false;
}

std::string keyword_of(const ContactModel& m, const std::string& mode) {
  if (mode == "normal") return m.normal == NormalModel::hentz ? "hentz" : "constant";
  if (mode == "damping") return m.damping == DampingModel::none ? "none" : "viscous";
  if (mode == "tangential") return m.tangential == TangentialModel::none ? "none" : "history";
  if (mode == "cohesion")
    return m.cohesion == CohesionModel::none
               ? "none"
               : (m.cohesion == CohesionModel::bond ? "bond" : "contact");
  if (mode == "rolling") return m.rolling == RollingModel::none ? "none" : "constant";
  return "";
}

std::vector<std::string> keywords_for(const std::string& mode) {
  std::vector<std::string> out;
  for (const auto& s : contact_registry())
    if (mode == s.mode) out.push_back(s.keyword);
  return out;
}

std::string format_registry() {
  std::ostringstream os;
  os << "Contact sub-models ([contact] MODE = \"KEYWORD\"); parameters are [[materials]] keys\n";
  std::string last;
  for (const auto& s : contact_registry()) {
    if (last != s.mode) os << "\n" << s.mode << ":\n";
    last = s.mode;
    os << "  " << s.keyword << "  -  " << s.summary << "\n";
    for (const auto& p : s.parameters) {
      os << "      " << p.key << " [" << p.unit << "]  " << p.meaning;
      if (const MaterialField* f = material_field(p.key)) os << "; allowed: " << allowed_range(*f);
      os << "\n";
    }
  }
  // Every property, also those no sub-model names (density), as every file
  // kind checks it: scenario and lab [[materials]], tillage [soil.particles],
  // calibration [[materials]] and the soil of a calibration.json.
  os << "\nmaterial properties ([[materials]] keys, calibration.json soil keys):\n";
  for (const auto& f : material_fields())
    os << "  " << f.key << " [" << f.unit << "]  " << f.meaning << "; allowed: " << allowed_range(f)
       << "\n";
  return os.str();
}

}  // namespace terron
