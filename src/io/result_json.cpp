#include "io/result_json.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "io/checked_file.hpp"

using nlohmann::json;

namespace terron {

namespace {

constexpr char kUndefinedReason[] =
    "undefined: no degrees of freedom left to estimate a scatter (as many data points as "
    "fitted parameters, e.g. a line through 2 points, or a single replicate)";

[[noreturn]] void refuse(const std::string& file, const std::string& key_path, double v) {
  std::ostringstream os;
  os << file << ": result " << key_path << " is " << v
     << " (expected a finite number); the run is stopped so that no result with a missing "
        "value is published";
  throw Error(os.str());
}

std::string child(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

void check(json& j, const std::string& path, const std::string& file) {
  if (j.is_array()) {
    for (std::size_t k = 0; k < j.size(); ++k)
      check(j[k], path + "[" + std::to_string(k) + "]", file);
    return;
  }
  if (j.is_number_float() && !std::isfinite(j.get<double>())) refuse(file, path, j.get<double>());
  if (!j.is_object()) return;
  // Keys added beside undefined standard errors are collected first: adding
  // keys while iterating would invalidate the iteration.
  std::vector<std::string> undefined;
  for (auto it = j.begin(); it != j.end(); ++it) {
    json& v = it.value();
    if (v.is_number_float() && std::isnan(v.get<double>()) && is_standard_error_key(it.key())) {
      v = nullptr;
      undefined.push_back(it.key());
    } else {
      check(v, child(path, it.key()), file);
    }
  }
  for (const std::string& k : undefined) j[k + "_undefined"] = kUndefinedReason;
}

}  // namespace

bool is_standard_error_key(const std::string& key) {
  return key.rfind("se_", 0) == 0 || key.find("_se_") != std::string::npos;
}

json checked_result_json(json j, const std::string& file) {
  check(j, "", file);
  return j;
}

void write_result_json(const std::filesystem::path& file, const json& j) {
  write_file_atomically(file, checked_result_json(j, file.string()).dump(2) + "\n");
}

void put_or_undefined(nlohmann::json& j, const std::string& key, double value,
                      const std::string& reason) {
  if (std::isfinite(value)) {
    j[key] = value;
  } else {
    j[key] = nullptr;
    j[key + "_undefined"] = reason;
  }
}

}  // namespace terron
