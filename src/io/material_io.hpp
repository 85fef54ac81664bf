// The one front door for a Material, whatever file it is in: a TOML table
// (scenario and lab [[materials]], tillage [soil.particles], calibration
// [[materials]]) and JSON (the soil of a calibration.json). Each reader
// validates through check_material, so the same bad value is refused with the
// same key and the same "allowed: ..." text in every file kind.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "contact/material.hpp"
#include "io/strict_toml.hpp"

namespace terron {

// One [[materials]]-style table: `name` and the registry's properties, all
// but `name` optional (Material's defaults); any other key is refused.
Material read_material(StrictTable& t);
// The file's [[materials]] entries.
std::vector<Material> read_materials(StrictTable& top);

// Every property under its registry key, and the name.
nlohmann::json material_to_json(const Material& m);
// The inverse of material_to_json; `where` starts every message ("cal.json:
// soil" gives "cal.json: soil.poisson_ratio = 0.6: ... allowed: ...").
// Throws Error for a missing key, a value that is not a number, or a value
// check_material refuses (a null, what a NaN is written as, is refused as one).
Material material_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace terron
