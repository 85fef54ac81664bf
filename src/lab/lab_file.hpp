// Lab-test files: a specimen, a material set and one virtual test (direct
// shear over a list of normal pressures, or unconfined compression), read
// with the same strict TOML rules as scenarios, run with results written
// atomically (OUT.incomplete -> OUT) as CSV curves, summary.json and PNG plots.
#pragma once
#include <string>

#include "run/runner.hpp"

namespace terron {

int run_lab_file(const std::string& path, const RunOptions& o);
// Validates a lab file and describes what it would run, without running.
std::string check_lab_file(const std::string& path);

}  // namespace terron
