// The PNG figures of a result folder, made by a tools/plot_*.py script. The
// CLI's own: the library is handed it as RunOptions::make_figures, so only
// the terron binary knows where the source tree's tools/ folder is.
#pragma once
#include <filesystem>
#include <string>

namespace terron {

// Runs tools/<script> on folder. Figures are a convenience: a missing python
// or matplotlib only warns (with `what`, e.g. "the PNG plots"). A figure that
// could not be written (the script's exit status 75: a full disk) is an
// error like any other result file: throws terron::Error with the script's
// message, which names the file.
void make_figures(const std::filesystem::path& folder, const std::string& script,
                  const std::string& what);

}  // namespace terron
