// The one table of contact sub-models: mode, keyword, what it does, and the
// material parameters it reads with their units; and the one table of
// material properties with the range every file kind accepts. The scenario
// reader accepts exactly these keywords, check_material applies exactly these
// ranges, and `terron --list-models` prints both tables.
#pragma once
#include <string>
#include <vector>

#include "contact/contact_model.hpp"
#include "contact/material.hpp"

namespace terron {

struct ModelParameter {
  const char* key;
  const char* unit;
  const char* meaning;
};

struct SubModel {
  const char* mode;     // normal, damping, tangential, cohesion, rolling
  const char* keyword;  // value in [contact] mode = "keyword"
  const char* summary;
  std::vector<ModelParameter> parameters;
};

const std::vector<SubModel>& contact_registry();

// A property of a Material: the key a file names it by (TOML [[materials]] and
// calibration.json's soil alike), and the range a run can use. A bound that
// is NAN is absent on that side.
struct MaterialField {
  const char* key;
  const char* unit;    // "-" for dimensionless
  const char* symbol;  // as the range is written: "0 <= angle < 90 deg"
  const char* meaning;
  double Material::*member;
  double min, max;
  bool min_inclusive, max_inclusive;
};

// In the order check_material reports them (the first bad one is named).
const std::vector<MaterialField>& material_fields();
// nullptr for a key that is not a material property.
const MaterialField* material_field(const std::string& key);
bool in_range(const MaterialField& f, double v);
// "0 <= angle < 90 deg": what follows "allowed: " in every refusal of the field.
std::string allowed_range(const MaterialField& f);
// Sets the mode of `model` from its keyword; false if the keyword is unknown.
bool select_sub_model(ContactModel& model, const std::string& mode, const std::string& keyword);
std::string keyword_of(const ContactModel& model, const std::string& mode);
std::vector<std::string> keywords_for(const std::string& mode);
std::string format_registry();

}  // namespace terron
