#include "calibrate/calibration_file.hpp"

#include <algorithm>
#include <sstream>

#include "calibrate/shear_box_rule.hpp"
#include "contact/registry.hpp"
#include "core/error.hpp"
#include "core/number_text.hpp"
#include "io/material_io.hpp"
#include "io/scenario.hpp"
#include "io/strict_toml.hpp"
#include "lab/lab_reader.hpp"

namespace terron {

namespace {

// A grid must be at least `min` distinct values for the fit it feeds.
void check_grid(StrictTable& t, const std::string& key, const std::vector<double>& v,
                std::size_t min, const char* why) {
  std::vector<double> u = v;
  std::sort(u.begin(), u.end());
  u.erase(std::unique(u.begin(), u.end()), u.end());
  if (u.size() < min)
    t.fail(key, "needs at least " + std::to_string(min) + " different values (" + why + "), got " +
                    std::to_string(u.size()));
}

// The paper's specimens (its sections on the direct shear and the compression
// tests): what fidelity = "paper" runs.
const SpecimenSize kPaperShearSpecimen{0.070, 0.060, 1.0e-3, 1.5e-3, "fidelity = \"paper\""};
const SpecimenSize kPaperCompressionSpecimen{0.050, 0.100, 1.5e-3, 2.0e-3, "fidelity = \"paper\""};
constexpr double kPaperShearDistance = 0.020;  // m

// [target]: the lab's soil; cohesion = 0 makes the target cohesionless.
void read_target(StrictTable& tg, CalibrationSpec& c) {
  CalibrationTarget& t = c.target;
  t.friction_angle_deg = tg.number("friction_angle_deg");
  if (!(t.friction_angle_deg > 0 && t.friction_angle_deg < 60))
    tg.fail("friction_angle_deg", "allowed: 0 < phi < 60 deg");
  t.cohesion = tg.number("cohesion");
  if (!(t.cohesion >= 0))
    tg.fail("cohesion", "must be >= 0 Pa (0: a cohesionless soil, calibrated without bonds)");
  c.cohesionless_target = t.cohesion == 0;
  t.youngs_modulus = tg.number("youngs_modulus", 0.0);
  if (!(t.youngs_modulus >= 0)) tg.fail("youngs_modulus", "must be >= 0 Pa (0: not given)");
  t.bulk_density = tg.number("bulk_density", 0.0);
  if (!(t.bulk_density >= 0)) tg.fail("bulk_density", "must be >= 0 kg/m^3 (0: not given)");
  t.adhesion = tg.number("adhesion", 0.0);
  if (!(t.adhesion >= 0)) tg.fail("adhesion", "must be >= 0 Pa");
  t.soil_metal_friction_deg = tg.number("soil_metal_friction_deg", 0.0);
  if (!(t.soil_metal_friction_deg >= 0 && t.soil_metal_friction_deg < 60))
    tg.fail("soil_metal_friction_deg", "allowed: 0 <= delta < 60 deg");
  c.allow_extrapolation = tg.boolean("allow_extrapolation", false);
  c.calibrate_youngs_modulus = tg.boolean("calibrate_youngs_modulus", false);
  if (c.calibrate_youngs_modulus && t.youngs_modulus <= 0)
    tg.fail("calibrate_youngs_modulus", "needs [target] youngs_modulus > 0");
  if (c.calibrate_youngs_modulus && c.cohesionless())
    tg.fail("calibrate_youngs_modulus",
            "measures E in unconfined compression, which a cohesionless soil (cohesion = 0) does "
            "not stand");
}

// [contact]: bonds for a cohesive target, none for a cohesionless one.
ContactModel read_calibration_contact(StrictTable& top, const CalibrationSpec& c) {
  ContactModel model;
  model.cohesion = CohesionModel::bond;
  if (top.has("contact")) {
    StrictTable ct = top.table("contact");
    read_contact_model(ct, model);
  }
  if (c.cohesionless() && model.cohesion != CohesionModel::none)
    top.fail("contact",
             "a cohesionless target (cohesion = 0) is calibrated without bonds: [contact] "
             "cohesion must be \"none\"");
  if (!c.cohesionless() && model.cohesion != CohesionModel::bond)
    top.fail("contact", "calibration sweeps bonded specimens: [contact] cohesion must be \"bond\"");
  return model;
}

// [sweep] deposition_friction_deg: the packings to try, densest (lowest
// friction) first, on the bond route only: its inversion says whether a
// packing's planes reach the target, which is how one is chosen.
void read_packing_candidates(StrictTable& sw, const toml::table& root, CalibrationSpec& c) {
  if (!sw.has("deposition_friction_deg")) return;
  if (!c.tensile_swept())
    sw.fail("deposition_friction_deg",
            "packings are tried on the bond route only: give tensile_strength (with cohesion_from "
            "= \"direct_shear\"), or set the one packing in [shear_specimen] and "
            "[compression_specimen]");
  c.deposition_candidates_deg =
      positive_numbers(sw, root["sweep"], "deposition_friction_deg", "deg");
  check_grid(sw, "deposition_friction_deg", c.deposition_candidates_deg, 2,
             "packings to choose among");
  const std::vector<double>& d = c.deposition_candidates_deg;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!(d[i] >= 0 && valid_deposition_friction_deg(d[i])))
      sw.fail("deposition_friction_deg", "entry " + std::to_string(i + 1) + " is " +
                                             number_text(d[i]) + "; " + kDepositionFrictionRange);
    if (i > 0 && !(d[i] > d[i - 1]))
      sw.fail("deposition_friction_deg",
              "entry " + std::to_string(i + 1) + " (" + number_text(d[i]) +
                  ") is not above the one before: give the packings densest (lowest friction) "
                  "first, the order they are tried in");
  }
}

// A bonded target's [sweep] without micro_cohesion and tensile_strength: the
// bond grids (and phi_mu, where also absent) from the target, on the route the
// rule was measured on (grid_from_target.hpp).
void take_bond_grids_from_target(StrictTable& sw, CalibrationSpec& c) {
  for (const char* key : {"shear_micro_cohesion", "tensile_to_cohesion"})
    if (sw.has(key))
      sw.fail(key,
              "not used when the grids come from the target (no micro_cohesion or "
              "tensile_strength given): they are swept on the direct-shear route with t as an "
              "axis; give the grids to use the compression route");
  if (sw.has("cohesion_from") && sw.string("cohesion_from") != "direct_shear")
    sw.fail("cohesion_from",
            "without micro_cohesion the grids come from the target, for the direct-shear route "
            "only: give micro_cohesion (and shear_micro_cohesion) for the compression route");
  const BondGridFromTarget g =
      bond_grid_from_target(c.target.friction_angle_deg, c.target.cohesion);
  c.bond_grids_from_target = true;  // read_sweep's route then defaults to direct_shear
  c.micro_cohesion = g.micro_cohesion;
  c.tensile_strengths = g.tensile_strength;
  c.micro_friction_from_target = !sw.has("micro_friction_deg");
  if (c.micro_friction_from_target) c.micro_friction_deg = g.micro_friction_deg;
}

// [sweep]: the grids (and the route they imply).
void read_sweep(StrictTable& sw, const toml::table& root, CalibrationSpec& c) {
  const CalibrationTarget& t = c.target;
  if (!c.cohesionless() && !sw.has("micro_cohesion") && !sw.has("tensile_strength"))
    take_bond_grids_from_target(sw, c);
  if (c.cohesionless())
    for (const char* key : {"micro_cohesion", "cohesion_from", "shear_micro_cohesion",
                            "tensile_strength", "tensile_to_cohesion", "extend_towards_target"})
      if (sw.has(key))
        sw.fail(key,
                "not used for a cohesionless target (cohesion = 0): phi is calibrated on "
                "micro_friction_deg alone, without bonds");
  if (c.cohesionless()) {
    c.micro_friction_from_target = !sw.has("micro_friction_deg");
    if (c.micro_friction_from_target)
      c.micro_friction_deg = friction_grid_from_target(t.friction_angle_deg);
  }
  if (!c.micro_friction_from_target)
    c.micro_friction_deg = positive_numbers(sw, root["sweep"], "micro_friction_deg", "deg");
  // With t swept, phi_mu may be one value: the planes drop an axis that does not vary.
  check_grid(sw, "micro_friction_deg", c.micro_friction_deg,
             sw.has("tensile_strength") || c.bond_grids_from_target ? 1 : 2, "a line phi(phi_mu)");
  // Each swept value becomes a grain's friction_angle_deg: the material's
  // range (the registry's), refused in the same words as in [[materials]].
  const MaterialField& phi_mu = *material_field("friction_angle_deg");
  for (double v : c.micro_friction_deg)
    if (!in_range(phi_mu, v))
      sw.fail("micro_friction_deg",
              "every entry is a friction_angle_deg; allowed: " + allowed_range(phi_mu));
  c.normal_pressures = positive_numbers(sw, root["sweep"], "normal_pressures", "Pa");
  check_grid(sw, "normal_pressures", c.normal_pressures, 2, "a Mohr-Coulomb envelope");
  if (!c.cohesionless() && !c.bond_grids_from_target) {
    c.micro_cohesion = positive_numbers(sw, root["sweep"], "micro_cohesion", "Pa");
    check_grid(sw, "micro_cohesion", c.micro_cohesion, 2, "a line c(c_mu)");
  }
  const std::string route =
      sw.string("cohesion_from", c.bond_grids_from_target ? "direct_shear" : "compression");
  if (route == "direct_shear")
    c.cohesion_test = CohesionTest::direct_shear;
  else if (route != "compression")
    sw.fail("cohesion_from",
            "got \"" + route +
                "\"; allowed: \"compression\" (the paper's: c "
                "from the UCS) or \"direct_shear\" (c and phi from the bonded soil's envelope)");
  if (c.cohesion_from_shear() && sw.has("shear_micro_cohesion"))
    sw.fail("shear_micro_cohesion",
            "not used with cohesion_from = \"direct_shear\": the shear "
            "sweep runs at every micro_cohesion");
  c.shear_micro_cohesion = sw.number("shear_micro_cohesion", 0.0);
  if (!(c.shear_micro_cohesion >= 0)) sw.fail("shear_micro_cohesion", "must be >= 0 Pa");
  if (sw.has("tensile_strength")) {
    if (!c.cohesion_from_shear())
      sw.fail("tensile_strength",
              "is swept on the direct-shear route only: set cohesion_from = \"direct_shear\"");
    if (sw.has("tensile_to_cohesion"))
      sw.fail("tensile_to_cohesion",
              "not used with tensile_strength (t is swept as an axis of its own): remove one");
    c.tensile_strengths = positive_numbers(sw, root["sweep"], "tensile_strength", "Pa");
    check_grid(sw, "tensile_strength", c.tensile_strengths, 2, "a plane in t");
  }
  if (sw.has("extend_towards_target") && !c.tensile_swept())
    sw.fail("extend_towards_target",
            "grows the grid of the bond route only: give tensile_strength");
  c.sweep_extensions_max = int(sw.integer("extend_towards_target", 2));
  if (c.sweep_extensions_max < 0 || c.sweep_extensions_max > 5)
    sw.fail("extend_towards_target",
            "got " + std::to_string(c.sweep_extensions_max) + "; allowed: 0 to 5 grid steps");
  c.tensile_to_cohesion = positive_number(sw, "tensile_to_cohesion", 1.0, "");
  read_packing_candidates(sw, root, c);
  sw.finish();
}

// The specimens and the two tests' settings (no compression for a cohesionless target).
void read_specimens_and_tests(StrictTable& top, const std::vector<Material>& mats,
                              const ContactModel& model, CalibrationSpec& c) {
  const double cmax =
      c.cohesionless() ? 0.0 : *std::max_element(c.micro_cohesion.begin(), c.micro_cohesion.end());
  if (c.cohesionless())
    for (const char* key : {"compression_specimen", "unconfined_compression"})
      if (top.has(key))
        top.fail(key,
                 "not used for a cohesionless target (cohesion = 0): its specimen does not "
                 "stand unconfined, so there is no compression test");
  for (const char* key : {"shear_specimen", "compression_specimen"}) {
    if (c.cohesionless() && std::string(key) == "compression_specimen") break;
    StrictTable sp = top.table(key);
    const bool shear = std::string(key) == "shear_specimen";
    const SpecimenSize& paper = shear ? kPaperShearSpecimen : kPaperCompressionSpecimen;
    if (c.packing_swept() && sp.has("deposition_friction_deg"))
      sp.fail("deposition_friction_deg",
              "is chosen among [sweep] deposition_friction_deg: remove one of them");
    SpecimenSpec s =
        read_specimen(sp, mats, model, c.seed, c.fidelity == Fidelity::paper ? &paper : nullptr);
    // Bonds form where tensile > 0: the specimen is bonded at the largest
    // swept strength, and each case then sets its own.
    s.soil.cohesion = cmax;
    s.soil.tensile_strength = c.tensile_swept() ? *std::max_element(c.tensile_strengths.begin(),
                                                                    c.tensile_strengths.end())
                                                : c.tied_tensile(cmax);
    (shear ? c.shear_specimen : c.compression_specimen) = s;
  }
  {
    StrictTable d = top.table("direct_shear");
    if (c.fidelity == Fidelity::paper) {
      if (d.has("shear_distance"))
        d.fail("shear_distance",
               "is set by fidelity = \"paper\" (20 mm): remove it, or the fidelity");
      c.shear.shear_distance = kPaperShearDistance;
    }
    read_direct_shear(d, c.shear);
    d.finish();
    if (!c.cohesionless()) {
      StrictTable u = top.table("unconfined_compression");
      read_compression(u, c.compression);
      u.finish();
    }
  }
}

// [verification]: tolerances and how many specimens each stage may use.
void read_verification(StrictTable& v, CalibrationSpec& c) {
  c.friction_tolerance_deg = positive_number(v, "friction_tolerance_deg", 1.0, "deg");
  if (c.cohesionless() && v.has("cohesion_tolerance"))
    v.fail("cohesion_tolerance",
           "is a fraction of the target's c, and a cohesionless target's c is 0: give "
           "cohesion_tolerance_pa");
  if (!c.cohesionless() && v.has("cohesion_tolerance_pa"))
    v.fail("cohesion_tolerance_pa",
           "is for a cohesionless target (cohesion = 0); this one's is cohesion_tolerance, a "
           "fraction");
  if (c.cohesionless() && v.has("compression_replicates"))
    v.fail("compression_replicates",
           "not used for a cohesionless target (cohesion = 0): no compression test");
  c.cohesion_tolerance = positive_number(v, "cohesion_tolerance", 0.05, "(a fraction)");
  c.cohesion_tolerance_pa = positive_number(v, "cohesion_tolerance_pa", 5e3, "Pa");
  c.youngs_modulus_tolerance = positive_number(v, "youngs_modulus_tolerance", 0.10, "(a fraction)");
  c.max_iterations = int(v.integer("max_iterations", 3));
  c.verify_shear_with_inverted_cohesion = v.boolean("shear_with_inverted_cohesion", false);
  if (c.cohesion_from_shear() && v.has("shear_with_inverted_cohesion"))
    v.fail("shear_with_inverted_cohesion",
           "not used with [sweep] cohesion_from = \"direct_shear\" (the shear is always bonded)");
  if (c.max_iterations < 1 || c.max_iterations > 10) v.fail("max_iterations", "allowed: 1 to 10");
  c.verification_replicates = int(v.integer("replicates", 1));
  if (c.verification_replicates < 1 || c.verification_replicates > 10)
    v.fail("replicates", "allowed: 1 to 10 specimens per verification test");
  c.verification_replicates_max_ = int(v.integer("replicates_max", 0));
  if (c.verification_replicates_max_ != 0 &&
      (c.verification_replicates_max_ < c.verification_replicates ||
       c.verification_replicates_max_ > 60))
    v.fail("replicates_max",
           "allowed: replicates (" + std::to_string(c.verification_replicates) +
               ") to 60 specimens, the most one sequential verification run may shear (0: the "
               "first batch alone)");
  c.verification_compression_replicates = int(v.integer("compression_replicates", 0));
  if (c.verification_compression_replicates < 0 || c.verification_compression_replicates > 20)
    v.fail("compression_replicates",
           "allowed: 1 to 20 specimens per verification compression test (0: as replicates)");
  c.verification_delivered_replicates = int(v.integer("delivered_replicates", 0));
  if (c.verification_delivered_replicates < 0 || c.verification_delivered_replicates > 40)
    v.fail("delivered_replicates",
           "allowed: 1 to 40 specimens for the delivered soil's shear (0: as replicates)");
  c.verification_delivered_replicates_max = int(v.integer("delivered_replicates_max", 0));
  if (c.verification_delivered_replicates_max != 0 &&
      (c.verification_delivered_replicates_max < c.delivered_replicates() ||
       c.verification_delivered_replicates_max > 200))
    v.fail("delivered_replicates_max",
           "allowed: delivered_replicates (" + std::to_string(c.delivered_replicates()) +
               ") to 200 specimens, the most the delivered soil's sequential check may use (0: "
               "the first batch alone)");
  v.finish();
}

}  // namespace

CalibrationSpec read_calibration_file(const std::string& path) {
  const std::string text = slurp_file(path, "calibration file");
  const toml::table root = parse_toml(text, path);
  StrictTable top(root, path, "");
  // Every top-level key read below (top.finish() then catches any missed here).
  top.refuse_unknown({"calibrate", "seed", "fidelity", "target", "materials", "contact", "sweep",
                      "shear_specimen", "compression_specimen", "direct_shear",
                      "unconfined_compression", "verification"});
  CalibrationSpec c;
  c.path = path;
  c.name = top.string("calibrate");
  if (c.name.empty() || c.name.find('/') != std::string::npos)
    top.fail("calibrate", "expected the run's name (no '/')");
  c.seed = std::uint64_t(top.integer("seed", 1));
  const std::string fidelity = top.string("fidelity", "file");
  if (fidelity == "paper")
    c.fidelity = Fidelity::paper;
  else if (fidelity != "file")
    top.fail("fidelity", "got \"" + fidelity +
                             "\"; allowed: \"file\" (the specimens the file gives) or "
                             "\"paper\" (the paper's specimen sizes and grains)");

  StrictTable tg = top.table("target");
  read_target(tg, c);
  tg.finish();

  const std::vector<Material> mats = read_materials(top);
  const ContactModel model = read_calibration_contact(top, c);
  StrictTable sw = top.table("sweep");
  read_sweep(sw, root, c);
  const CalibrationTarget& t = c.target;
  // A packing's macro friction exceeds its grains' (interlocking adds to
  // sliding): a target below the smallest swept phi_mu cannot be reached.
  const double phimu_min =
      *std::min_element(c.micro_friction_deg.begin(), c.micro_friction_deg.end());
  if (t.friction_angle_deg <= phimu_min && !c.allow_extrapolation)
    tg.fail("friction_angle_deg",
            "the target is below the smallest swept micro-friction (" + std::to_string(phimu_min) +
                " deg), and a packing's macro friction exceeds its grains': lower the grid");
  read_specimens_and_tests(top, mats, model, c);
  if (top.has("verification")) {
    StrictTable v = top.table("verification");
    read_verification(v, c);
  }
  top.finish();
  if (c.cohesion_from_shear()) c.verify_shear_with_inverted_cohesion = true;
  return c;
}

namespace {

std::string list(const std::vector<double>& v, double scale) {
  std::ostringstream s;
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i] * scale;
  return s.str();
}

// What `terron check` says of the cohesion axes: the swept c_mu (and t), or
// that a cohesionless target has none.
std::string cohesion_lines(const CalibrationSpec& c) {
  if (c.cohesionless())
    return "  micro-cohesion       none (a cohesionless target: no bonds, phi from phi_mu)\n";
  return "  micro-cohesion       " + list(c.micro_cohesion, 1e-3) + " kPa (" +
         (c.cohesion_from_shear() ? std::string("c and phi from the bonded direct shear at each")
                                  : "shear sweep at " + number_text(c.shear_micro_cohesion * 1e-3) +
                                        " kPa, c from the UCS") +
         (c.tensile_swept()
              ? "; tensile strength swept)\n  tensile strength     " +
                    list(c.tensile_strengths, 1e-3) + " kPa (bond_planes: phi and c planes)\n"
              : "; tensile = " + number_text(c.tensile_to_cohesion) + " c_mu)\n") +
         (c.bond_grids_from_target
              ? "  bond grids           from the target (the file gives none): "
                "grid_from_target.hpp's rule; the sweep grows where they miss\n"
              : "");
}

std::string compression_line(const CalibrationSpec& c) {
  if (c.cohesionless())
    return "  compression specimen none (a cohesionless soil does not stand unconfined)\n";
  std::ostringstream os;
  os << "  compression specimen " << c.compression_specimen.diameter << " x "
     << c.compression_specimen.height << " m, grains " << c.compression_specimen.radius_min << "-"
     << c.compression_specimen.radius_max << " m, platen " << c.compression.platen_velocity
     << " m/s to strain " << c.compression.final_strain << "\n";
  return os.str();
}

// The box against ASTM D3080's size rule, where it falls short.
// How the specimens settle: the packings tried in turn, or the one they have.
std::string packing_line(const CalibrationSpec& c) {
  if (c.packing_swept())
    return "  packing              deposited at " + list(c.deposition_candidates_deg, 1) +
           " deg in turn: the sweep runs at each until one's planes reach the target (that one "
           "kept; none: the closest)\n";
  const double shear = deposition_friction_deg(c.shear_specimen);
  const double compression = deposition_friction_deg(c.compression_specimen);
  return "  packing              deposited at " + number_text(shear) + " deg" +
         (c.cohesionless() || compression == shear
              ? std::string()
              : " (compression specimen: " + number_text(compression) + " deg)") +
         "\n";
}

std::string shear_box_line(const SpecimenSpec& s) {
  const std::string note = shear_box_size_note(s.diameter, s.height, s.radius_max);
  return note.empty() ? "" : "  shear box size       " + note + "\n";
}

}  // namespace

std::string describe_calibration(const CalibrationSpec& c) {
  std::ostringstream os;
  os << "calibration " << c.name << " (" << c.path << ")\n"
     << "  target               phi " << c.target.friction_angle_deg << " deg, c "
     << c.target.cohesion << " Pa"
     << (c.target.youngs_modulus > 0 ? ", E " + number_text(c.target.youngs_modulus) + " Pa"
                                     : std::string())
     << "\n"
     << "  micro-friction       " << list(c.micro_friction_deg, 1) << " deg"
     << (c.micro_friction_from_target ? " (from the target: the file gives none)" : "") << "\n"
     << "  normal pressures     " << list(c.normal_pressures, 1e-3) << " kPa\n"
     << cohesion_lines(c) << "  cases                "
     << c.micro_friction_deg.size() *
            (c.normal_pressures.size() * c.shear_envelopes_per_friction() +
             (c.cohesion_from_shear() ? 0 : c.micro_cohesion.size()))
     << " in the sweep, up to "
     << c.max_iterations * (c.verification_replicates_max() * c.normal_pressures.size() +
                            c.compression_replicates())
     << " in the verification (" << c.verification_replicates << " specimen"
     << (c.verification_replicates > 1 ? "s" : "")
     << (c.verification_replicates_max() > c.verification_replicates
             ? " (as many more at a time while undecided, up to " +
                   std::to_string(c.verification_replicates_max()) + ")"
             : std::string())
     << " per shear test"
     << (c.cohesionless()
             ? std::string()
             : ", " + std::to_string(c.compression_replicates()) + " per compression test")
     << "), " << c.delivered_replicates() * c.normal_pressures.size()
     << " for the delivered soil's check (" << c.delivered_replicates() << " specimens of its own"
     << (c.delivered_replicates_max() > c.delivered_replicates()
             ? ", then as many more at a time while undecided, up to " +
                   std::to_string(c.delivered_replicates_max())
             : std::string())
     << ")\n"
     << "  specimens            "
     << (c.fidelity == Fidelity::paper
             ? "the paper's (fidelity = \"paper\"; about 50 h on 2 cores, BENCHMARKS.md)"
             : "the file's")
     << "\n"
     << "  shear specimen       " << c.shear_specimen.diameter << " x " << c.shear_specimen.height
     << " m, grains " << c.shear_specimen.radius_min << "-" << c.shear_specimen.radius_max
     << " m, shear " << c.shear.shear_distance << " m at " << c.shear.shear_velocity
     << " m/s, peak over " << c.shear.peak_window << " m\n"
     << shear_box_line(c.shear_specimen) << compression_line(c) << packing_line(c)
     << "  verification         |phi - target| <= " << c.friction_tolerance_deg << " deg, "
     << (c.cohesionless() ? "|c| <= " + number_text(c.cohesion_tolerance_pa) + " Pa"
                          : "|c/target - 1| <= " + number_text(c.cohesion_tolerance))
     << ", " << c.max_iterations << " runs at most\n"
     << "calibration file is valid\n";
  return os.str();
}

}  // namespace terron
