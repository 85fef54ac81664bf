// What a file is, from its one top-level kind key: `name` (a scenario),
// `test` (a lab test), `till` (a tillage pass) or `calibrate` (a calibration),
// found with a single parse (scenarios/README.md).
#pragma once
#include <string>

namespace terron {

enum class FileKind { scenario, lab, tillage, calibration };

// Throws terron::Error for a file that cannot be read or parsed, and for one
// with two kind keys (which reader would be meant is then a guess).
FileKind file_kind(const std::string& path);
// "a tillage file (top-level `till = ...`)" and the like, for messages.
const char* file_kind_name(FileKind kind);

}  // namespace terron
