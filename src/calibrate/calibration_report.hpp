// What a calibration leaves for people and for tillage scenes: report.md with
// the tables and PNG figures (tools/plot_calibration.py, in the spirit of the
// paper's figures 3 to 8), and soil.toml, the calibrated [[materials]] entry.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>

namespace terron {

void write_soil_toml(const std::filesystem::path& file, const nlohmann::json& calibration);
// report.md and the figures in folder; a missing matplotlib only warns.
void write_calibration_report(const std::filesystem::path& folder,
                              const nlohmann::json& calibration);

}  // namespace terron
