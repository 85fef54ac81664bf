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
#include "lab/lab_protocol.hpp"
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
  std::unique_ptr<LabProtocol> protocol;  // the test's settings and how to run it
};

std::string test_keywords() {
  std::string k;
  for (const LabProtocolEntry& e : lab_protocols())
    k += (k.empty() ? "\"" : ", \"") + std::string(e.keyword) + "\"";
  return k;
}

LabFile read_lab(const std::string& path, const std::string& text) {
  const toml::table root = parse_toml(text, path);
  StrictTable top(root, path, "");
  // Every top-level key read below (top.finish() then catches any missed
  // here): the common ones and each registered test's section.
  std::vector<std::string> keys = {"test", "name", "seed", "materials", "contact", "specimen"};
  for (const LabProtocolEntry& e : lab_protocols()) keys.push_back(e.keyword);
  top.refuse_unknown(keys);
  LabFile f;
  f.test = top.string("test");
  const LabProtocolEntry* entry = find_lab_protocol(f.test);
  if (!entry) top.fail("test", "allowed: " + test_keywords());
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
  f.protocol = entry->make();
  StrictTable settings = top.table(entry->keyword);
  f.protocol->read(settings, root[entry->keyword]);
  settings.finish();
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
          {"deposition_friction_deg", deposition_friction_deg(s)},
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
  os << "  deposited            at phi " << deposition_friction_deg(s)
     << " deg until KE / sum(m g r) < " << s.settle_kinetic_ratio << "\n";
  os << "  contact model        cohesion=" << keyword_of(s.model, "cohesion")
     << ", bond distance factor " << s.model.bond_distance_factor << ", bonds start unloaded "
     << (s.model.bond_starts_unloaded ? "yes" : "no") << "\n";
  os << "  soil                 phi_mu " << s.soil.friction_angle_deg << " deg, c_mu "
     << s.soil.cohesion << " Pa, t " << s.soil.tensile_strength << " Pa, E "
     << s.soil.youngs_modulus << " Pa, nu " << s.soil.poisson_ratio << "\n";
  os << f.protocol->describe();
  os << "lab file is valid\n";
  return os.str();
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
  const LabOutcome outcome = f.protocol->run(specimen, f.specimen, tmp, !o.quiet);
  j.update(outcome.summary);
  // Every number is checked (a NaN peak, UCS or modulus is an error naming
  // its key), so a published summary has no silent nulls.
  write_result_json(tmp / "summary.json", j);
  if (o.make_figures) o.make_figures(tmp, "plot_lab.py", "the PNG plots");
  publish_output(folders);
  if (!o.quiet) std::fprintf(stderr, "terron: results in %s\n", out.string().c_str());
  if (!outcome.undefined.empty()) {
    std::fprintf(stderr, "terron: %s: %s\n", path.c_str(), outcome.undefined.c_str());
    return 3;
  }
  return 0;
}

}  // namespace terron
