// A virtual lab test behind one interface. A lab file names its test with
// `test = "<keyword>"` and gives its settings in a section of that name; the
// registry (lab_protocols) is the one list of tests the reader accepts.
// Adding a test (say a triaxial) is one new file with a LabProtocol and one
// row in lab_protocols.cpp (README, "Adding a lab test").
#pragma once
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/strict_toml.hpp"
#include "lab/specimen.hpp"
#include "world/world.hpp"

namespace terron {

// What a test gives back for summary.json, and whether one of its results has
// no value (the lab file then exits 3, the reason is in the summary).
struct LabOutcome {
  nlohmann::json summary = nlohmann::json::object();
  std::string undefined;  // "" when every result is defined
};

class LabProtocol {
 public:
  virtual ~LabProtocol() = default;
  // Reads the test's section (`node` is the same table for arrays); refuses
  // bad values through `section` (file:line: [section] key = value ...).
  virtual void read(StrictTable& section, const toml::node_view<const toml::node>& node) = 0;
  // The lines `terron check` prints for the settings.
  virtual std::string describe() const = 0;
  // Runs on a copy of the specimen, writes its curves into folder.
  virtual LabOutcome run(const World& specimen, const SpecimenSpec& spec,
                         const std::filesystem::path& folder, bool progress) const = 0;
};

struct LabProtocolEntry {
  const char* keyword;  // test = "keyword", and the settings section [keyword]
  const char* summary;
  std::unique_ptr<LabProtocol> (*make)();
};
const std::vector<LabProtocolEntry>& lab_protocols();
// The entry for a keyword; nullptr when there is none.
const LabProtocolEntry* find_lab_protocol(const std::string& keyword);

// The protocols (one file each).
std::unique_ptr<LabProtocol> make_direct_shear_protocol();
std::unique_ptr<LabProtocol> make_compression_protocol();

}  // namespace terron
