// The direct shear test as a lab protocol: [direct_shear] normal_pressures
// and the shear settings; one curve and one summary entry per pressure.
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "core/number_text.hpp"
#include "core/side_by_side.hpp"
#include "io/checked_file.hpp"
#include "lab/direct_shear.hpp"
#include "lab/lab_protocol.hpp"
#include "lab/lab_reader.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace terron {

namespace {

std::string curve_file_name(double p) {
  return "shear_" + std::to_string(int(std::lround(p))) + "Pa.csv";
}

std::string write_shear_curve(const fs::path& folder, double p, const DirectShearResult& r) {
  const std::string csv = curve_file_name(p);
  std::ostringstream c;
  c << "displacement_m,shear_force_N,area_m2,shear_stress_Pa,normal_stress_Pa,platen_rise_m\n";
  for (const auto& q : r.curve)
    c << q.displacement << "," << q.shear_force << "," << q.area << "," << q.shear_stress << ","
      << q.normal_stress << "," << q.platen_rise << "\n";
  write_file_atomically(folder / csv, c.str());
  return csv;
}

class DirectShearProtocol : public LabProtocol {
 public:
  void read(StrictTable& d, const toml::node_view<const toml::node>& node) override {
    pressures_ = positive_numbers(d, node, "normal_pressures", "Pa");
    // Each pressure's curve is a file named by it: two that round to the same
    // name would leave one file for two tests.
    for (std::size_t k = 0; k < pressures_.size(); ++k)
      for (std::size_t i = 0; i < k; ++i)
        if (curve_file_name(pressures_[i]) == curve_file_name(pressures_[k]))
          d.fail("normal_pressures", "entries " + std::to_string(i + 1) + " and " +
                                         std::to_string(k + 1) + " (" + number_text(pressures_[i]) +
                                         " and " + number_text(pressures_[k]) +
                                         " Pa) give the same curve file " +
                                         curve_file_name(pressures_[k]) + ": each pressure once");
    read_direct_shear(d, shear_);
  }

  std::string describe() const override {
    std::ostringstream os;
    os << "  normal pressures    ";
    for (double p : pressures_) os << " " << p;
    os << " Pa\n  shear                " << shear_.shear_distance << " m at "
       << shear_.shear_velocity << " m/s, peak over " << shear_.peak_window << " m\n";
    return os.str();
  }

  LabOutcome run(const World& specimen, const SpecimenSpec& s, const fs::path& folder,
                 bool progress) const override {
    // The pressures are independent tests of copies of one specimen: they run
    // side by side, one per thread, each with the same bits as alone.
    const SideBySidePlan plan = side_by_side_plan(pressures_.size(), omp_get_max_threads());
    if (progress && plan.jobs > 1)
      std::fprintf(stderr, "terron: %d pressures at a time, %d thread%s each\n", plan.jobs,
                   plan.threads_per_job, plan.threads_per_job == 1 ? "" : "s");
    std::vector<DirectShearResult> results(pressures_.size());
    run_side_by_side(pressures_.size(), plan, [&](std::size_t k) {
      DirectShearSpec ds = shear_;
      ds.normal_pressure = pressures_[k];
      ds.progress = progress;
      if (progress) std::fprintf(stderr, "terron: direct shear at %.0f Pa\n", pressures_[k]);
      results[k] = run_direct_shear(specimen, s.diameter, s.height, ds);
    });
    json tests = json::array();
    for (std::size_t k = 0; k < pressures_.size(); ++k) {
      const double p = pressures_[k];
      const DirectShearResult& r = results[k];
      tests.push_back({{"normal_pressure_Pa", p},
                       {"curve", write_shear_curve(folder, p, r)},
                       {"peak_shear_stress_Pa", r.peak_shear_stress},
                       {"displacement_at_peak_m", r.displacement_at_peak},
                       {"normal_stress_at_peak_Pa", r.normal_stress_at_peak},
                       {"residual_shear_stress_Pa", r.residual_shear_stress},
                       {"normal_stress_mean_Pa", r.normal_stress_mean},
                       {"normal_pressure_max_deviation", r.normal_pressure_max_deviation},
                       {"inertial_number", r.inertial_number},
                       {"kinetic_to_elastic_max", r.kinetic_to_elastic_max},
                       {"wall_seconds", r.wall_seconds},
                       {"shear_wall_seconds", r.shear_wall_seconds},
                       {"consolidation_steps", r.consolidation_steps},
                       {"shear_steps", r.shear_steps},
                       {"bonds_before_consolidation", r.bonds_before_consolidation},
                       {"bonds_at_shear_start", r.bonds_at_shear_start},
                       {"bonds_at_end", r.bonds_at_end}});
    }
    LabOutcome o;
    json& j = o.summary;
    j["shear_velocity_m_s"] = shear_.shear_velocity;
    j["servo"] = {{"gain", shear_.servo_gain},
                  {"integral_gain", shear_.servo_integral_gain},
                  {"max_speed_m_s", shear_.servo_max_speed},
                  {"deviation_window_m", shear_.record_every}};
    j["shear_distance_m"] = shear_.shear_distance;
    j["peak_window_m"] = shear_.peak_window;
    j["peak"] =
        "largest mean shear stress over peak_window_m of displacement; its normal stress is the "
        "mean over the same window (both on the overlap area): the envelope's point";
    j["area_correction"] =
        "shear and normal stress use the overlap area of the two halves' circular sections";
    j["tests"] = tests;
    return o;
  }

 private:
  std::vector<double> pressures_;
  DirectShearSpec shear_;
};

}  // namespace

std::unique_ptr<LabProtocol> make_direct_shear_protocol() {
  return std::make_unique<DirectShearProtocol>();
}

}  // namespace terron
