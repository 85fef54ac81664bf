// Readers shared by lab files and calibration files: the [specimen]-like
// tables, the test settings and arrays of numbers, each refusing bad values
// with file:line: [section] key = value and what was expected.
#pragma once
#include <toml++/toml.h>

#include <string>
#include <vector>

#include "contact/material.hpp"
#include "io/strict_toml.hpp"
#include "lab/compression.hpp"
#include "lab/direct_shear.hpp"
#include "lab/specimen.hpp"

namespace terron {

double positive_number(StrictTable& t, const std::string& key, double fallback, const char* unit);
// A non-empty array of numbers > 0 (or >= 0 with allow_zero) under key.
std::vector<double> positive_numbers(StrictTable& t, const toml::node_view<const toml::node>& node,
                                     const std::string& key, const char* unit,
                                     bool allow_zero = false);
// A specimen's size and grains, when something other than its table sets them.
struct SpecimenSize {
  double diameter, height, radius_min, radius_max;  // m
  const char* set_by;                               // named in the error for a key given too
};
// A specimen table: geometry, radii, deposition; soil and wall by material name.
// With `preset`, the size and grains are its, and the table may not give them.
SpecimenSpec read_specimen(StrictTable& sp, const std::vector<Material>& materials,
                           const ContactModel& model, std::uint64_t seed,
                           const SpecimenSize* preset = nullptr);
// [direct_shear] settings other than the pressures; [unconfined_compression].
void read_direct_shear(StrictTable& d, DirectShearSpec& spec);
void read_compression(StrictTable& c, CompressionSpec& spec);

}  // namespace terron
