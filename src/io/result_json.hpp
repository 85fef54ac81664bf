// Result JSON without silent values. JSON has no NaN or infinity (nlohmann
// writes them as null without a word), so every number of a result is
// checked before it is written: a non-finite value is an error naming its
// key, except a standard error that is undefined because no degrees of
// freedom are left (a line through 2 points, the UCS of 1 replicate). That
// one is written as null with the reason beside it, under "<key>_undefined".
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace terron {

// The keys whose NaN means "undefined" rather than "broken": standard errors
// ("se_..." or "..._se_...").
bool is_standard_error_key(const std::string& key);

// j[key] = value, or, when value is not finite, null with `reason` under
// "<key>_undefined": for results that a measurement can leave undefined (a
// Mohr-Coulomb c when the envelope's phi has no Mohr circle).
void put_or_undefined(nlohmann::json& j, const std::string& key, double value,
                      const std::string& reason);

// j with each NaN standard error replaced as above. Throws terron::Error
// "<file>: result <key path> is <value> (expected a finite number) ..." for
// any other non-finite number; `file` is the file the result was meant for.
nlohmann::json checked_result_json(nlohmann::json j, const std::string& file);

// checked_result_json, then j.dump(2) + "\n" through write_file_atomically.
void write_result_json(const std::filesystem::path& file, const nlohmann::json& j);

}  // namespace terron
