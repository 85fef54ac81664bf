// The one table of contact sub-models: mode, keyword, what it does, and the
// material parameters it reads with their units. The scenario reader accepts
// exactly these keywords; `terron --list-models` prints the table.
#pragma once
#include <string>
#include <vector>

#include "contact/contact_model.hpp"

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
// Sets the mode of `model` from its keyword; false if the keyword is unknown.
bool select_sub_model(ContactModel& model, const std::string& mode, const std::string& keyword);
std::string keyword_of(const ContactModel& model, const std::string& mode);
std::vector<std::string> keywords_for(const std::string& mode);
std::string format_registry();

}  // namespace terron
