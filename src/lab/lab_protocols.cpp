// The registry of lab tests: one row per protocol.
#include "lab/lab_protocol.hpp"

namespace terron {

const std::vector<LabProtocolEntry>& lab_protocols() {
  static const std::vector<LabProtocolEntry> table = {
      {"direct_shear",
       "split cylindrical box, servo-held normal pressure, the upper half sheared at constant "
       "speed; peak and residual shear stress per pressure",
       make_direct_shear_protocol},
      {"unconfined_compression",
       "the mould removed, a rigid platen driven down at constant speed; UCS (first failure), "
       "strain at the peak, initial Young's modulus",
       make_compression_protocol},
  };
  return table;
}

const LabProtocolEntry* find_lab_protocol(const std::string& keyword) {
  for (const LabProtocolEntry& e : lab_protocols())
    if (keyword == e.keyword) return &e;
  return nullptr;
}

}  // namespace terron
