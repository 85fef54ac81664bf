#include "io/material_io.hpp"

#include <cmath>
#include <sstream>

#include "contact/registry.hpp"
#include "core/error.hpp"
#include "core/number_text.hpp"

namespace terron {

namespace {

// calibration.json files written before the constant-model, rolling and softening
// keys were part of the soil lack them: those take the Material defaults.
bool optional_in_json(const std::string& key) {
  return key == "rolling_friction" || key == "stiffness_normal" || key == "stiffness_ratio" ||
         key == "bond_softening";
}

}  // namespace

Material read_material(StrictTable& t) {
  Material m;
  m.name = t.string("name");
  // any_number: a nan or inf is check_material's to refuse, with the range.
  for (const MaterialField& f : material_fields()) m.*f.member = t.any_number(f.key, m.*f.member);
  t.finish();
  if (const MaterialProblem p = check_material(m)) t.fail(p.key, p.what);
  return m;
}

std::vector<Material> read_materials(StrictTable& top) {
  std::vector<Material> mats;
  for (StrictTable& mt : top.array_of_tables("materials")) mats.push_back(read_material(mt));
  return mats;
}

nlohmann::json material_to_json(const Material& m) {
  nlohmann::json j = {{"name", m.name}};
  for (const MaterialField& f : material_fields()) j[f.key] = m.*f.member;
  return j;
}

Material material_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw Error(where + ": expected an object with the material's properties");
  Material m;
  if (!j.contains("name") || !j["name"].is_string())
    throw Error(where + ".name: expected the material's name (a string)");
  m.name = j["name"].get<std::string>();
  for (const MaterialField& f : material_fields()) {
    if (!j.contains(f.key)) {
      if (optional_in_json(f.key)) continue;
      throw Error(where + ": is missing the required key '" + f.key + "'");
    }
    const nlohmann::json& v = j[f.key];
    if (v.is_null())
      m.*f.member = NAN;  // how a NaN is written to JSON
    else if (v.is_number())
      m.*f.member = v.get<double>();
    else
      throw Error(where + "." + f.key + " = " + v.dump() + ": expected a number");
  }
  if (const MaterialProblem p = check_material(m)) {
    // Named as written (a null for a NaN), like a TOML file's key = value.
    const nlohmann::json& v = j.at(p.key);
    const std::string value = v.is_number() ? number_text(v.get<double>()) : v.dump();
    throw Error(where + "." + p.key + " = " + value + ": " + p.what);
  }
  return m;
}

}  // namespace terron
