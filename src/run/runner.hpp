// Runs a scenario's stages with output, checkpoints and progress. Results are
// written to OUT.incomplete/ and renamed to OUT/ only when the run finished,
// so a half-written run never looks finished and never replaces earlier
// results; an unstable run stops there with its last good checkpoint.
#pragma once
#include <filesystem>
#include <functional>
#include <string>

#include "io/scenario.hpp"
#include "run/output_folders.hpp"
#include "world/run_state.hpp"
#include "world/world.hpp"

namespace terron {

// Makes the PNG figures of a result folder with tools/<script> (e.g.
// "plot_lab.py"), before the folder is published; `what` names them in a
// warning when they could not be made (no python or matplotlib). A figure that
// could not be written (a full disk) throws terron::Error, like any result file.
using FigureMaker = std::function<void(const std::filesystem::path& folder,
                                       const std::string& script, const std::string& what)>;

struct RunOptions {
  std::string output_dir;  // empty: out/<scenario name>
  bool force = false;      // replace an existing OUT once the new run has finished
  bool quiet = false;
  std::string restart;     // checkpoint to continue from
  double stop_after = -1;  // s of simulated time, for tests of interrupted runs (-1: no)
  // The figures of lab, tillage and calibration results. Empty: none. The
  // library runs no programs itself: the CLI passes app/figures.hpp's.
  FigureMaker make_figures;
};

// Where a run named `name` writes (output_folders.hpp: the rules that keep a
// user's files safe).
inline OutputFolders check_output_folders(const RunOptions& o, const std::string& name) {
  return check_output_folders(o.output_dir, o.force, name);
}

// Exit codes: 0 finished, 3 unstable (diagnostic printed, checkpoint kept).
int run_scenario(const Scenario& s, const RunOptions& o);

// The stage loop alone (no files): for tests and tools.
void apply_stage_start(const Scenario& s, std::size_t stage, World& w);
bool stage_finished(const Scenario& s, const World& w, const RunState& rs);
double kinetic_ratio(const World& w);
// The same without the grains' spin: a grain spinning in (near) frictionless
// contacts does no work on its neighbours, and keeps its spin for seconds.
double translational_kinetic_ratio(const World& w);
// One VTK frame of the particles, walls and tools (runner.cpp), and "2m05s"-style durations.
class VtkSeriesWriter;
void write_vtk_frame(VtkSeriesWriter& vtk, const World& w);
std::string duration_text(double seconds);
std::string rs_hash_hex(std::uint64_t h);

}  // namespace terron
