// The terron command line: parses arguments and hands over to the library.
// No physics here.
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/figures.hpp"
#include "app/thread_choice.hpp"
#include "calibrate/calibrate.hpp"
#include "calibrate/calibration_file.hpp"
#include "calibrate/calibration_report.hpp"
#include "calibrate/case_team.hpp"
#include "contact/registry.hpp"
#include "core/error.hpp"
#include "core/thread_governor.hpp"
#include "io/checkpoint.hpp"
#include "io/file_kind.hpp"
#include "io/scenario.hpp"
#include "lab/lab_file.hpp"
#include "run/runner.hpp"
#include "run/setup.hpp"
#include "tillage/tillage_file.hpp"
#include "tillage/tillage_pass.hpp"

namespace fs = std::filesystem;

namespace {

using Kind = terron::FileKind;
Kind kind_of(const std::string& path) { return terron::file_kind(path); }
const char* kind_name(Kind k) { return terron::file_kind_name(k); }

// An output folder that cannot be one is refused before anything is read or
// made, naming the path (not as a filesystem exception later).
void check_output_path(const std::string& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  const fs::path out(dir);
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw terron::Error("output folder " + dir +
                        " exists and is not a folder; choose another with -o");
  fs::path parent = out.parent_path();
  while (!parent.empty() && !fs::exists(parent, ec)) parent = parent.parent_path();
  if (parent.empty()) parent = ".";
  if (!fs::is_directory(parent, ec))
    throw terron::Error("output folder " + dir + ": " + parent.string() +
                        " is not a folder, so the results cannot be written there");
  if (access(parent.c_str(), W_OK | X_OK) != 0)
    throw terron::Error("output folder " + dir + ": " + parent.string() +
                        " is not writable, so the results cannot be written there");
}

// Lab and tillage runs have no checkpoints to restart from or stop with, and
// a calibration is run by `terron calibrate`.
void refuse_for_kind(Kind kind, const std::string& path, const terron::RunOptions& opts) {
  if (kind == Kind::scenario) return;
  if (!opts.restart.empty())
    throw terron::Error("--restart: " + path + " is " + kind_name(kind) +
                        ", which cannot be restarted from a checkpoint (only scenario files can)");
  if (opts.stop_after >= 0)
    throw terron::Error("--stop-after: " + path + " is " + kind_name(kind) +
                        ", which cannot be stopped with a checkpoint (only scenario files can)");
}

int check_file(const std::string& path, const std::string& restart, const std::string& reference) {
  const Kind kind = kind_of(path);
  terron::RunOptions opts;
  opts.restart = restart;
  refuse_for_kind(kind, path, opts);
  if (!reference.empty() && kind != Kind::calibration)
    throw terron::Error("--reference: " + path + " is " + kind_name(kind) +
                        "; a reference calibration is compared only by calibration files");
  switch (kind) {
    case Kind::calibration:
      std::cout << terron::describe_calibration(terron::read_calibration_file(path));
      if (!reference.empty()) {
        terron::read_reference_calibration(reference);
        std::cout << "  reference            " << reference << " is a calibration.json\n";
      }
      return 0;
    case Kind::tillage:
      std::cout << terron::describe_tillage(terron::read_tillage_file(path));
      return 0;
    case Kind::lab:
      std::cout << terron::check_lab_file(path);
      return 0;
    case Kind::scenario:
      break;
  }
  const terron::Scenario s = terron::read_scenario(path);
  terron::World w;
  terron::build_world(s, w);
  std::cout << terron::format_derived(s, w, terron::derive(s, w));
  if (!restart.empty()) {
    terron::RunState rs;
    terron::load_checkpoint(restart, w, rs, s.hash);
    std::cout << "  checkpoint           " << restart << ": t = " << w.time << " s, step "
              << w.step_count << ", stage " << rs.stage + 1 << " of " << s.stages.size() << "\n";
  }
  std::cout << "scenario is valid\n";
  return 0;
}

int run_file(const std::string& path, const terron::RunOptions& opts) {
  const Kind kind = kind_of(path);
  if (kind == Kind::calibration)
    throw terron::Error(path + " is " + kind_name(kind) + ": run it with `terron calibrate " +
                        path + "`");
  refuse_for_kind(kind, path, opts);
  check_output_path(opts.output_dir);
  if (kind == Kind::lab) return terron::run_lab_file(path, opts);
  if (kind == Kind::tillage) return terron::run_tillage_file(path, opts);
  return terron::run_scenario(terron::read_scenario(path), opts);
}

int calibrate_file(const std::string& path, const terron::CalibrateOptions& cal) {
  // In an MPI job the other ranks wait for rank 0's word: rank 0 alone checks.
  if (!terron::team::is_root()) return terron::run_calibration_file(path, cal);
  try {
    const Kind kind = kind_of(path);
    if (kind != Kind::calibration)
      throw terron::Error(path + " is " + kind_name(kind) +
                          ", not a calibration file: run it with `terron run " + path + "`");
    check_output_path(cal.run.output_dir);
  } catch (...) {
    terron::stop_worker_ranks();
    throw;
  }
  return terron::run_calibration_file(path, cal);
}

// A simulated time: finite and >= 0 (CLI11's NonNegativeNumber lets nan through).
const CLI::Validator kSimulatedTime(
    [](std::string& text) {
      double v = 0;
      if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || v < 0)
        return std::string("expected a finite time >= 0 s, got " + text);
      return std::string();
    },
    "SECONDS");

// A count of threads or jobs: a whole number from 1 (0 and below mean
// nothing) to 1024 (beyond, each thread's stack alone would fill memory).
const CLI::Validator kPositiveCount(
    [](std::string& text) {
      long v = 0;
      if (!CLI::detail::lexical_cast(text, v) || v < 1 || v > 1024)
        return std::string("expected a whole number from 1 to 1024, got " + text);
      return std::string();
    },
    "N");

// "rank k: " in an MPI job of several ranks, else nothing.
std::string rank_prefix() {
  return terron::team::size() > 1 ? "rank " + std::to_string(terron::team::rank()) + ": " : "";
}

// A worker rank's own error cannot reach rank 0 through the collectives it
// waits in: it ends the whole job (rank 0's errors release the workers).
void end_worker_job(int code) {
  if (terron::team::size() > 1 && !terron::team::is_root()) terron::team::abort_job(code);
}

}  // namespace

// The CLI; main() wraps it in the MPI job's start and finish.
int run_cli(int argc, char** argv) {
  CLI::App app{"terron: discrete element simulation of frictional-cohesive soil and tillage tools"};
  app.require_subcommand(0, 1);
  bool list_models = false;
  app.add_flag("--list-models", list_models, "print the contact sub-models and their parameters");

  auto* run = app.add_subcommand("run", "run a scenario, lab or tillage file");
  std::string scenario_path;
  terron::RunOptions opts;
  opts.make_figures = terron::make_figures;
  int threads = 0;
  run->add_option("scenario", scenario_path, "scenario, lab or tillage file (TOML)")->required();
  run->add_option("-o,--output", opts.output_dir, "output folder (default out/<name>)");
  run->add_flag("--force", opts.force, "replace an existing output folder once the run finished");
  run->add_flag("-q,--quiet", opts.quiet, "no progress on stderr");
  run->add_option("--threads", threads,
                  "OpenMP threads (default: the cores other processes leave idle)")
      ->check(kPositiveCount);
  run->add_option("--restart", opts.restart, "continue from this checkpoint (.h5)");
  run->add_option("--stop-after", opts.stop_after,
                  "stop at this simulated time [s] with a checkpoint (exit code 4)")
      ->check(kSimulatedTime);

  auto* calibrate = app.add_subcommand(
      "calibrate",
      "calibrate micro parameters to a lab-measured soil (sweep, fit, invert, verify)");
  std::string calibration_path;
  terron::CalibrateOptions cal;
  cal.run.make_figures = terron::make_figures;
  calibrate->add_option("file", calibration_path, "calibration file (TOML)")->required();
  calibrate->add_option("-o,--output", cal.run.output_dir, "output folder (default out/<name>)");
  calibrate->add_flag("--force", cal.run.force, "replace an existing output folder once finished");
  calibrate->add_flag("-q,--quiet", cal.run.quiet, "no progress on stderr");
  calibrate->add_option("--jobs", cal.jobs, "cases run at once (default: the cores)")
      ->check(kPositiveCount);
  calibrate->add_option("--reference", cal.reference,
                        "a higher-fidelity run's calibration.json: the report says how far "
                        "this run's fits and parameters are from it");

  auto* check = app.add_subcommand("check", "validate a file of any kind and print what it runs");
  std::string check_path;
  check->add_option("scenario", check_path, "scenario, lab, tillage or calibration file (TOML)")
      ->required();
  std::string check_restart, check_reference;
  check->add_option("--restart", check_restart,
                    "also check that this checkpoint (.h5) can continue the scenario");
  check->add_option("--reference", check_reference,
                    "also check this reference calibration.json (calibration files)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (list_models) {
      std::cout << terron::format_registry();
      return 0;
    }
    const bool default_threads = *run && threads == 0 && !std::getenv("OMP_NUM_THREADS");
    if (default_threads) {
      double busy = 0;
      threads = terron::idle_core_count(busy);
      if (!opts.quiet && threads < omp_get_num_procs())
        std::fprintf(stderr,
                     "terron: other processes keep %.1f of %d cores busy: running on %d "
                     "thread%s (--threads N to choose)\n",
                     busy, omp_get_num_procs(), threads, threads == 1 ? "" : "s");
    }
    if (threads > 0) omp_set_num_threads(threads);
    // A default count keeps following the load while the run goes on (from the count just set).
    if (default_threads)
      terron::set_thread_governor(
          std::make_unique<terron::ThreadGovernor>(omp_get_num_procs(), !opts.quiet));
    if (terron::team::size() > 1 && !*calibrate) {
      if (!terron::team::is_root()) throw terron::TeamStopped("");
      throw terron::Error("only `terron calibrate` runs over MPI ranks (its cases spread over "
                          "them); run this without mpirun");
    }
    if (*check) return check_file(check_path, check_restart, check_reference);
    if (*calibrate) return calibrate_file(calibration_path, cal);
    if (*run) return run_file(scenario_path, opts);
    std::cout << app.help();
    return 0;
  } catch (const terron::TeamStopped&) {
    return 0;  // a worker rank released by rank 0, which reports why
  } catch (const terron::Error& e) {
    std::fprintf(stderr, "terron: %serror: %s\n", rank_prefix().c_str(), e.what());
    end_worker_job(2);
    return 2;
  } catch (const fs::filesystem_error& e) {
    // A folder that could not be made or moved (read-only, a file in the way):
    // the user's to fix, so named as such rather than as an internal error.
    std::fprintf(stderr, "terron: %serror: %s%s%s: %s\n", rank_prefix().c_str(),
                 e.path1().c_str(), e.path2().empty() ? "" : " -> ", e.path2().c_str(),
                 e.code().message().c_str());
    end_worker_job(2);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "terron: %sinternal error: %s\n", rank_prefix().c_str(), e.what());
    end_worker_job(1);
    return 1;
  }
}

int main(int argc, char** argv) {
  terron::bound_openmp_spin(argv);  // may start this program again: before MPI
  try {
    terron::team::start(argc, argv);
  } catch (const terron::Error& e) {
    std::fprintf(stderr, "terron: error: %s\n", e.what());
    return 2;
  }
  const int code = run_cli(argc, argv);
  terron::team::finish();
  return code;
}
