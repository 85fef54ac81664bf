// The terron command line: parses arguments and hands over to the library.
// No physics here.
#include <omp.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "calibrate/calibrate.hpp"
#include "calibrate/calibration_file.hpp"
#include "contact/registry.hpp"
#include "core/error.hpp"
#include "io/scenario.hpp"
#include "lab/lab_file.hpp"
#include "tillage/tillage_file.hpp"
#include "tillage/tillage_pass.hpp"
#include "run/runner.hpp"
#include "run/setup.hpp"
#include "app/thread_choice.hpp"

int main(int argc, char** argv) {
  terron::prefer_passive_openmp_wait(argv);
  CLI::App app{"terron: discrete element simulation of frictional-cohesive soil and tillage tools"};
  app.require_subcommand(0, 1);
  bool list_models = false;
  app.add_flag("--list-models", list_models, "print the contact sub-models and their parameters");

  auto* run = app.add_subcommand("run", "run a scenario");
  std::string scenario_path;
  terron::RunOptions opts;
  int threads = 0;
  run->add_option("scenario", scenario_path, "scenario file (TOML)")->required();
  run->add_option("-o,--output", opts.output_dir, "output folder (default out/<name>)");
  run->add_flag("--force", opts.force, "replace an existing output folder once the run finished");
  run->add_flag("-q,--quiet", opts.quiet, "no progress on stderr");
  run->add_option("--threads", threads, "OpenMP threads (default: all cores)");
  run->add_option("--restart", opts.restart, "continue from this checkpoint (.h5)");
  run->add_option("--stop-after", opts.stop_after,
                  "stop at this simulated time [s] with a checkpoint (exit code 4)");

  auto* calibrate = app.add_subcommand(
      "calibrate",
      "calibrate micro parameters to a lab-measured soil (sweep, fit, invert, verify)");
  std::string calibration_path;
  terron::CalibrateOptions cal;
  calibrate->add_option("file", calibration_path, "calibration file (TOML)")->required();
  calibrate->add_option("-o,--output", cal.run.output_dir, "output folder (default out/<name>)");
  calibrate->add_flag("--force", cal.run.force, "replace an existing output folder once finished");
  calibrate->add_flag("-q,--quiet", cal.run.quiet, "no progress on stderr");
  calibrate->add_option("--jobs", cal.jobs, "cases run at once (default: the cores)");
  calibrate->add_option("--reference", cal.reference,
                        "a higher-fidelity run's calibration.json: the report says how far "
                        "this run's fits and parameters are from it");

  auto* check = app.add_subcommand("check", "validate a scenario and print derived quantities");
  std::string check_path;
  check->add_option("scenario", check_path, "scenario file (TOML)")->required();

  CLI11_PARSE(app, argc, argv);
  try {
    if (list_models) {
      std::cout << terron::format_registry();
      return 0;
    }
    if (*run && threads == 0 && !std::getenv("OMP_NUM_THREADS")) {
      double busy = 0;
      threads = terron::idle_core_count(busy);
      if (!opts.quiet && threads < omp_get_num_procs())
        std::fprintf(stderr,
                     "terron: other processes keep %.1f of %d cores busy: running on %d "
                     "thread%s (--threads N to choose)\n",
                     busy, omp_get_num_procs(), threads, threads == 1 ? "" : "s");
    }
    if (threads > 0) omp_set_num_threads(threads);
    if (*check) {
      if (terron::is_calibration_file(check_path)) {
        std::cout << terron::describe_calibration(terron::read_calibration_file(check_path));
        return 0;
      }
      if (terron::is_tillage_file(check_path)) {
        std::cout << terron::describe_tillage(terron::read_tillage_file(check_path));
        return 0;
      }
      if (terron::is_lab_file(check_path)) {
        std::cout << terron::check_lab_file(check_path);
        return 0;
      }
      const terron::Scenario s = terron::read_scenario(check_path);
      terron::World w;
      terron::build_world(s, w);
      std::cout << terron::format_derived(s, w, terron::derive(s, w));
      std::cout << "scenario is valid\n";
      return 0;
    }
    if (*calibrate) return terron::run_calibration_file(calibration_path, cal);
    if (*run) {
      if (terron::is_lab_file(scenario_path)) return terron::run_lab_file(scenario_path, opts);
      if (terron::is_tillage_file(scenario_path))
        return terron::run_tillage_file(scenario_path, opts);
      const terron::Scenario s = terron::read_scenario(scenario_path);
      return terron::run_scenario(s, opts);
    }
    std::cout << app.help();
    return 0;
  } catch (const terron::Error& e) {
    std::fprintf(stderr, "terron: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "terron: internal error: %s\n", e.what());
    return 1;
  }
}
