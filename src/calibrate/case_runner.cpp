#include "calibrate/case_runner.hpp"

#include <sstream>

#include "io/checked_file.hpp"

namespace fs = std::filesystem;

namespace terron {

namespace {

void write_curve(const fs::path& file, const LabCase& c, const LabCaseResult& r) {
  std::ostringstream o;
  if (c.kind == LabCase::Kind::shear) {
    o << "displacement_m,shear_stress_Pa,normal_stress_Pa,platen_rise_m\n";
    for (const auto& p : r.curve) o << p[0] << "," << p[1] << "," << p[2] << "," << p[3] << "\n";
  } else {
    o << "strain,axial_stress_Pa,bonds_intact\n";
    for (const auto& p : r.curve) o << p[0] << "," << p[1] << "," << p[2] << "\n";
  }
  write_file_atomically(file, o.str());
}

}  // namespace

CaseRunner::CaseRunner(LabCaseSetup setup, fs::path work_dir)
    : setup_(std::move(setup)), work_dir_(std::move(work_dir)) {}

std::vector<LabCaseResult> CaseRunner::run(const std::vector<LabCase>& cases,
                                           const std::string& stage) {
  provide_specimens_for(cases, setup_);
  const std::vector<LabCaseResult> r = run_lab_cases(cases, setup_);
  for (std::size_t k = 0; k < cases.size(); ++k) {
    (r[k].reused ? reused_ : run_)++;
    const std::string file = "curves/" + stage + "_" + r[k].hash + ".csv";
    write_curve(work_dir_ / file, cases[k], r[k]);
    curves_.push_back({{"stage", stage},
                       {"test", cases[k].kind == LabCase::Kind::shear ? "shear" : "compression"},
                       {"micro_friction_deg", cases[k].micro_friction_deg},
                       {"micro_cohesion_Pa", cases[k].micro_cohesion},
                       {"tensile_strength_Pa", cases[k].tensile_strength},
                       {"contact_youngs_modulus_Pa", cases[k].youngs_modulus},
                       {"normal_pressure_Pa", cases[k].normal_pressure},
                       {"file", file}});
  }
  return r;
}

}  // namespace terron
