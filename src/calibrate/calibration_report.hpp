// What a calibration leaves for people and for tillage scenes: report.md with
// the tables and PNG figures (tools/plot_calibration.py, in the spirit of the
// paper's figures 3 to 8), and soil.toml, the calibrated [[materials]] entry.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "run/runner.hpp"

namespace terron {

// How far a calibration's fitted relations, inverted and final parameters and
// achieved properties are from those of a reference (higher-fidelity) run:
// {"file", "settings", "rows": [{quantity, unit, this, reference, difference,
// relative}]}. Throws terron::Error naming the file when it is not a
// calibration.json.
nlohmann::json compare_calibrations(const nlohmann::json& calibration,
                                    const nlohmann::json& reference,
                                    const std::string& reference_file);
// Reads and checks a reference calibration.json (before anything runs).
nlohmann::json read_reference_calibration(const std::string& file);

void write_soil_toml(const std::filesystem::path& file, const nlohmann::json& calibration);
// report.md and, with make_figures, the figures in folder (a missing
// matplotlib only warns).
void write_calibration_report(const std::filesystem::path& folder,
                              const nlohmann::json& calibration,
                              const FigureMaker& make_figures = {});

}  // namespace terron
