#include "lab/specimen_cache.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "contact/registry.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "io/checked_file.hpp"
#include "io/checkpoint.hpp"
#include "run/runner.hpp"
#include "world/run_state.hpp"

namespace fs = std::filesystem;

namespace terron {

namespace {

// Every property, in the registry's order (the order the hash text has
// always had), so that a property added to Material is hashed too.
void put_material(std::ostream& os, const Material& m) {
  os << m.name;
  for (const MaterialField& f : material_fields()) {
    // A brittle bond (no softening) is what every specimen cached before the key had:
    // written only when set, so that those keep their names.
    if (f.member == &Material::bond_softening && m.bond_softening == 0.0) continue;
    os << ' ' << m.*f.member;
  }
  os << '\n';
}

nlohmann::json report_json(const SpecimenReport& r) {
  return {{"seeds", r.seeds},
          {"particles", r.particles},
          {"bonds", r.bonds},
          {"height_m", r.height},
          {"porosity", r.porosity},
          {"coordination", r.coordination},
          {"settle_time_s", r.settle_time}};
}

}  // namespace

std::uint64_t specimen_hash(const SpecimenSpec& s) {
  std::ostringstream os;
  os.precision(17);
  os << "terron specimen 1\n"
     << s.diameter << ' ' << s.height << ' ' << s.radius_min << ' ' << s.radius_max << ' '
     << s.seeds << ' ' << s.seed << ' ' << s.settle_kinetic_ratio << ' ' << s.settle_max_time << ' '
     << s.local_damping << ' ' << s.precompression << ' ' << s.form_bonds << ' '
     << s.time_step_fraction << '\n';
  // Written only when it differs from the soil's friction (the same specimen
  // otherwise), so that every specimen cached before the key keeps its name.
  if (deposition_friction_deg(s) != s.soil.friction_angle_deg)
    os << "deposition " << s.deposition_friction_deg << '\n';
  // The precompression servo's stiffness took in the dashpot's share from here on
  // (walls.hpp, contact_stiffness): a precompressed specimen settles otherwise.
  if (s.precompression > 0) os << "servo with dashpot\n";
  // Bond strengths act only on bonds formed at the end: specimens for a
  // sweep over them are one specimen (bonded or not is what matters).
  Material soil = s.soil;
  if (s.model.cohesion == CohesionModel::bond) {
    soil.cohesion = soil.cohesion > 0;
    soil.tensile_strength = soil.tensile_strength > 0;
  }
  put_material(os, soil);
  put_material(os, s.wall);
  const ContactModel& m = s.model;
  os << int(m.normal) << ' ' << int(m.damping) << ' ' << int(m.tangential) << ' ' << int(m.cohesion)
     << ' ' << int(m.rolling) << ' ' << m.bond_distance_factor << ' ' << m.bond_starts_unloaded
     << ' ' << m.bond_reform << '\n';
  const std::string text = os.str();
  Fnv1a h;
  h.bytes(text.data(), text.size());
  return h.h;
}

World load_or_make_specimen(const SpecimenSpec& spec, const std::string& cache_dir,
                            SpecimenReport& report, bool* reused) {
  if (reused) *reused = false;
  if (cache_dir.empty()) return make_specimen(spec, report);
  const std::uint64_t hash = specimen_hash(spec);
  const fs::path base = fs::path(cache_dir) / ("specimen-" + rs_hash_hex(hash));
  const fs::path h5 = base.string() + ".h5", js = base.string() + ".json";
  if (fs::exists(h5) && fs::exists(js)) {
    World w;
    w.materials = {spec.soil, spec.wall};
    w.model = spec.model;
    Wall bottom, mould;
    bottom.name = "base";
    mould.name = "mould";
    mould.shape = WallShape::cylinder;
    w.walls = {bottom, mould};
    w.prepare();
    RunState rs;
    load_checkpoint(h5.string(), w, rs, hash);
    std::ifstream in(js);
    nlohmann::json j;
    try {
      in >> j;
      report.seeds = j.at("seeds");
      report.particles = j.at("particles");
      report.bonds = j.at("bonds");
      report.height = j.at("height_m");
      report.porosity = j.at("porosity");
      report.coordination = j.at("coordination");
      report.settle_time = j.at("settle_time_s");
    } catch (const std::exception& e) {
      throw Error(js.string() + ": not a specimen report (" + e.what() +
                  "); delete it and its .h5 to make the specimen again");
    }
    if (reused) *reused = true;
    return w;
  }
  World w = make_specimen(spec, report);
  fs::create_directories(cache_dir);
  save_checkpoint(h5.string(), w, RunState{}, hash);
  write_file_atomically(js, report_json(report).dump(2) + "\n");
  return w;
}

}  // namespace terron
