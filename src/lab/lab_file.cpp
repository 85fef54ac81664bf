#include "lab/lab_file.hpp"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "contact/registry.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "io/checked_file.hpp"
#include "io/material_io.hpp"
#include "io/result_json.hpp"
#include "io/scenario.hpp"
#include "io/strict_toml.hpp"
#include "lab/compression.hpp"
#include "lab/direct_shear.hpp"
#include "lab/lab_reader.hpp"
#include "lab/specimen.hpp"
#include "lab/specimen_cache.hpp"
#include "run/runner.hpp"

namespace fs = std::filesystem;

namespace terron {

namespace {

struct LabFile {
  std::string name, test;
  SpecimenSpec specimen;
  std::vector<double> pressures;
  DirectShearSpec shear;
  CompressionSpec compression;
};

LabFile read_lab(const std::string& path, const std::string& text) {
  const toml::table root = parse_toml(text, path);
  StrictTable top(root, path, "");
  // Every top-level key read below (top.finish() then catches any missed here).
  top.refuse_unknown({"test", "name", "seed", "materials", "contact", "specimen", "direct_shear",
                      "unconfined_compression"});
  LabFile f;
  f.test = top.string("test");
  if (f.test != "direct_shear" && f.test != "unconfined_compression")
    top.fail("test", "allowed: \"direct_shear\" or \"unconfined_compression\"");
  f.name = top.string("name");
  const std::uint64_t seed = std::uint64_t(top.integer("seed", 1));
  const std::vector<Material> mats = read_materials(top);
  ContactModel model;
  if (top.has("contact")) {
    StrictTable c = top.table("contact");
    read_contact_model(c, model);
  }
  StrictTable sp = top.table("specimen");
  f.specimen = read_specimen(sp, mats, model, seed);
  if (f.test == "direct_shear") {
    StrictTable d = top.table("direct_shear");
    f.pressures = positive_numbers(d, root["direct_shear"], "normal_pressures", "Pa");
    read_direct_shear(d, f.shear);
    d.finish();
  } else {
    StrictTable c = top.table("unconfined_compression");
    read_compression(c, f.compression);
    c.finish();
  }
  top.finish();
  return f;
}

nlohmann::json specimen_json(const SpecimenSpec& s, const SpecimenReport& r) {
  return {{"diameter_m", s.diameter},
          {"target_height_m", s.height},
          {"radius_min_m", s.radius_min},
          {"radius_max_m", s.radius_max},
          {"seeds", r.seeds},
          {"particles", r.particles},
          {"height_m", r.height},
          {"porosity", r.porosity},
          {"coordination", r.coordination},
          {"bonds", r.bonds},
          {"settle_time_s", r.settle_time},
          {"settle_kinetic_ratio", s.settle_kinetic_ratio},
          {"precompression_Pa", s.precompression},
          {"bond_distance_factor", s.model.bond_distance_factor},
          {"bond_starts_unloaded", s.model.bond_starts_unloaded},
          {"loading", "rigid platens"},
          {"cohesion_model", keyword_of(s.model, "cohesion")}};
}

}  // namespace

std::string check_lab_file(const std::string& path) {
  const LabFile f = read_lab(path, slurp_file(path, "lab file"));
  const SpecimenSpec& s = f.specimen;
  std::ostringstream os;
  os << "lab file " << f.name << " (" << path << "): " << f.test << "\n";
  os << "  specimen             " << s.diameter << " m across, " << s.height << " m high, radii "
     << s.radius_min << " .. " << s.radius_max << " m, "
     << (s.seeds > 0 ? std::to_string(s.seeds) + " seeds" : std::string("seeds to fill the height"))
     << "\n";
  os << "  at rest              KE / sum(m g r) < " << s.settle_kinetic_ratio << "\n";
  os << "  contact model        cohesion=" << keyword_of(s.model, "cohesion")
     << ", bond distance factor " << s.model.bond_distance_factor << ", bonds start unloaded "
     << (s.model.bond_starts_unloaded ? "yes" : "no") << "\n";
  os << "  soil                 phi_mu " << s.soil.friction_angle_deg << " deg, c_mu "
     << s.soil.cohesion << " Pa, t " << s.soil.tensile_strength << " Pa, E "
     << s.soil.youngs_modulus << " Pa, nu " << s.soil.poisson_ratio << "\n";
  if (f.test == "direct_shear") {
    os << "  normal pressures    ";
    for (double p : f.pressures) os << " " << p;
    os << " Pa\n  shear                " << f.shear.shear_distance << " m at "
       << f.shear.shear_velocity << " m/s, peak over " << f.shear.peak_window << " m\n";
  } else {
    os << "  platen               " << f.compression.platen_velocity << " m/s to strain "
       << f.compression.final_strain << "\n";
  }
  os << "lab file is valid\n";
  return os.str();
}

bool is_lab_file(const std::string& path) {
  const std::string text = slurp_file(path, "lab file");
  return parse_toml(text, path).contains("test");
}

int run_lab_file(const std::string& path, const RunOptions& o) {
  const std::string text = slurp_file(path, "lab file");
  const LabFile f = read_lab(path, text);
  const OutputFolders folders = check_output_folders(o, f.name);
  const fs::path out = folders.final_dir, tmp = folders.work_dir;
  prepare_work_folder(folders);
  if (!o.quiet) std::fprintf(stderr, "terron: making the specimen (%s)\n", f.name.c_str());
  SpecimenReport rep;
  // Kept beside the results: a rerun or a sweep with the same specimen
  // settings loads it instead of depositing it again.
  const fs::path cache = out.parent_path() / "specimens";
  bool reused = false;
  SpecimenSpec specimen_spec = f.specimen;
  specimen_spec.progress = !o.quiet;
  const World specimen = load_or_make_specimen(specimen_spec, cache.string(), rep, &reused);
  if (!o.quiet && reused)
    std::fprintf(stderr, "terron: reused the specimen saved in %s\n", cache.string().c_str());
  nlohmann::json j;
  bool ucs_undefined = false;
  j["program"] = "terron";
  j["status"] = "finished";
  j["test"] = f.test;
  j["name"] = f.name;
  j["file"] = path;
  j["specimen"] = specimen_json(f.specimen, rep);
  j["specimen"]["checkpoint"] =
      (cache / ("specimen-" + rs_hash_hex(specimen_hash(f.specimen)) + ".h5")).string();
  j["specimen"]["reused"] = reused;
  j["soil"] = {{"friction_angle_deg", f.specimen.soil.friction_angle_deg},
               {"cohesion_Pa", f.specimen.soil.cohesion},
               {"tensile_strength_Pa", f.specimen.soil.tensile_strength},
               {"youngs_modulus_Pa", f.specimen.soil.youngs_modulus},
               {"poisson_ratio", f.specimen.soil.poisson_ratio}};
  if (f.test == "direct_shear") {
    nlohmann::json tests = nlohmann::json::array();
    for (double p : f.pressures) {
      DirectShearSpec ds = f.shear;
      ds.normal_pressure = p;
      ds.progress = !o.quiet;
      if (!o.quiet) std::fprintf(stderr, "terron: direct shear at %.0f Pa\n", p);
      const DirectShearResult r =
          run_direct_shear(specimen, f.specimen.diameter, f.specimen.height, ds);
      const std::string csv = "shear_" + std::to_string(int(std::lround(p))) + "Pa.csv";
      std::ostringstream c;
      c << "displacement_m,shear_force_N,area_m2,shear_stress_Pa,normal_stress_Pa,platen_rise_m\n";
      for (const auto& q : r.curve)
        c << q.displacement << "," << q.shear_force << "," << q.area << "," << q.shear_stress << ","
          << q.normal_stress << "," << q.platen_rise << "\n";
      write_file_atomically(tmp / csv, c.str());
      tests.push_back({{"normal_pressure_Pa", p},
                       {"curve", csv},
                       {"peak_shear_stress_Pa", r.peak_shear_stress},
                       {"displacement_at_peak_m", r.displacement_at_peak},
                       {"normal_stress_at_peak_Pa", r.normal_stress_at_peak},
                       {"residual_shear_stress_Pa", r.residual_shear_stress},
                       {"normal_stress_mean_Pa", r.normal_stress_mean},
                       {"normal_pressure_max_deviation", r.normal_pressure_max_deviation},
                       {"inertial_number", r.inertial_number},
                       {"kinetic_to_elastic_max", r.kinetic_to_elastic_max},
                       {"wall_seconds", r.wall_seconds},
                       {"shear_wall_seconds", r.shear_wall_seconds},
                       {"consolidation_steps", r.consolidation_steps},
                       {"shear_steps", r.shear_steps}});
    }
    j["shear_velocity_m_s"] = f.shear.shear_velocity;
    j["servo"] = {{"gain", f.shear.servo_gain},
                  {"integral_gain", f.shear.servo_integral_gain},
                  {"max_speed_m_s", f.shear.servo_max_speed},
                  {"deviation_window_m", f.shear.record_every}};
    j["shear_distance_m"] = f.shear.shear_distance;
    j["peak_window_m"] = f.shear.peak_window;
    j["peak"] =
        "largest mean shear stress over peak_window_m of displacement; its normal stress is the "
        "mean over the same window (both on the overlap area): the envelope's point";
    j["area_correction"] =
        "shear and normal stress use the overlap area of the two halves' circular sections";
    j["tests"] = tests;
  } else {
    if (!o.quiet) std::fprintf(stderr, "terron: unconfined compression\n");
    CompressionSpec cs = f.compression;
    cs.progress = !o.quiet;
    const CompressionResult r = run_unconfined_compression(specimen, f.specimen.diameter, cs);
    std::ostringstream c;
    c << "strain,axial_stress_Pa\n";
    for (const auto& q : r.curve) c << q.strain << "," << q.stress << "\n";
    write_file_atomically(tmp / "compression.csv", c.str());
    j["platen_velocity_m_s"] = f.compression.platen_velocity;
    // A curve that never fell below its largest stress has no strength: the
    // largest stress is reported as what it is, and the UCS as undefined.
    j["largest_stress_Pa"] = r.ucs;
    j["peak_passed"] = r.peak_passed;
    if (r.peak_passed) {
      j["ucs_Pa"] = r.ucs;
    } else {
      j["ucs_Pa"] = nullptr;
      j["ucs_Pa_undefined"] = "the stress did not fall " + std::to_string(int(100 * cs.peak_drop)) +
                              " % below its largest value by strain " +
                              std::to_string(r.curve.empty() ? 0.0 : r.curve.back().strain) +
                              " ([unconfined_compression] max_strain)";
      ucs_undefined = true;
    }
    j["strain_at_peak"] = r.strain_at_peak;
    j["youngs_modulus_Pa"] = r.youngs_modulus;
    j["youngs_modulus_fit"] = "least squares between 10 % and 50 % of the peak, before it";
    j["inertial_number"] = r.inertial_number;
    j["kinetic_to_elastic_max"] = r.kinetic_to_elastic_max;
    j["wall_seconds"] = r.wall_seconds;
    j["steps"] = r.steps;
    j["curve"] = "compression.csv";
  }
  // Every number is checked (a NaN peak, UCS or modulus is an error naming
  // its key), so a published summary has no silent nulls.
  write_result_json(tmp / "summary.json", j);
  if (o.make_figures) o.make_figures(tmp, "plot_lab.py", "the PNG plots");
  publish_output(folders);
  if (!o.quiet) std::fprintf(stderr, "terron: results in %s\n", out.string().c_str());
  if (ucs_undefined) {
    std::fprintf(stderr, "terron: %s: the compression curve did not pass a peak: no UCS\n",
                 path.c_str());
    return 3;
  }
  return 0;
}

}  // namespace terron
