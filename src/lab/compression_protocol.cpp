// Unconfined compression as a lab protocol: [unconfined_compression]
// settings; one curve, the UCS (first failure) or why there is none.
#include <cstdio>
#include <sstream>

#include "io/checked_file.hpp"
#include "lab/compression.hpp"
#include "lab/lab_protocol.hpp"
#include "lab/lab_reader.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace terron {

namespace {

class CompressionProtocol : public LabProtocol {
 public:
  void read(StrictTable& c, const toml::node_view<const toml::node>&) override {
    read_compression(c, spec_);
  }

  std::string describe() const override {
    std::ostringstream os;
    os << "  platen               " << spec_.platen_velocity << " m/s to strain "
       << spec_.final_strain << "\n";
    return os.str();
  }

  LabOutcome run(const World& specimen, const SpecimenSpec& s, const fs::path& folder,
                 bool progress) const override {
    if (progress) std::fprintf(stderr, "terron: unconfined compression\n");
    CompressionSpec cs = spec_;
    cs.progress = progress;
    const CompressionResult r = run_unconfined_compression(specimen, s.diameter, cs);
    std::ostringstream c;
    c << "strain,axial_stress_Pa,bonds_intact\n";
    for (const auto& q : r.curve) c << q.strain << "," << q.stress << "," << q.bonds << "\n";
    write_file_atomically(folder / "compression.csv", c.str());
    LabOutcome o;
    json& j = o.summary;
    j["platen_velocity_m_s"] = spec_.platen_velocity;
    // A curve that never fell below a peak has no strength: the largest
    // stress is reported as what it is, and the UCS as undefined.
    j["largest_stress_Pa"] = r.ucs;
    j["peak_passed"] = r.peak_passed;
    if (r.peak_passed) {
      j["ucs_Pa"] = r.ucs;
    } else {
      j["ucs_Pa"] = nullptr;
      o.undefined = "the stress did not fall " + std::to_string(int(100 * cs.peak_drop)) +
                    " % below a peak by strain " +
                    std::to_string(r.curve.empty() ? 0.0 : r.curve.back().strain) +
                    " ([unconfined_compression] max_strain): no UCS";
      j["ucs_Pa_undefined"] = o.undefined;
    }
    j["ucs_rule"] = "the first failure: the first peak the stress falls peak_drop below";
    j["strain_at_peak"] = r.strain_at_peak;
    j["youngs_modulus_Pa"] = r.youngs_modulus;
    j["youngs_modulus_fit"] = "least squares between 10 % and 50 % of the peak, before it";
    j["inertial_number"] = r.inertial_number;
    j["kinetic_to_elastic_max"] = r.kinetic_to_elastic_max;
    j["wall_seconds"] = r.wall_seconds;
    j["steps"] = r.steps;
    j["curve"] = "compression.csv";
    return o;
  }

 private:
  CompressionSpec spec_;
};

}  // namespace

std::unique_ptr<LabProtocol> make_compression_protocol() {
  return std::make_unique<CompressionProtocol>();
}

}  // namespace terron
