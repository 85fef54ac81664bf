// `terron calibrate FILE`: the paper's micro-macro calibration from sweep to
// verified micro parameters (the paper's eqs. 7 and 8; docs/model.md):
//   1. sweep direct shear over micro-friction x normal pressure and unconfined
//      compression over micro-friction x micro-cohesion, on one shear and one
//      compression specimen;
//   2. fit a Mohr-Coulomb envelope per micro-friction, phi(phi_mu) as a line,
//      macro c = UCS (1 - sin phi) / (2 cos phi) against c_mu as a line per
//      phi_mu, and its slope c/c_mu = a phi_mu^2 + b;
//   3. invert for the target phi and c;
//   4. verify by running both tests at the inverted parameters, correcting
//      phi_mu on one line through every envelope so far and c_mu on eq. 8's
//      slope, until within tolerance or out of iterations.
// Writes calibration.json, soil.toml, report.md, curves/ and PNG figures.
#pragma once
#include <string>

#include "run/runner.hpp"

namespace terron {

struct CalibrateOptions {
  RunOptions run;  // output folder, --force, --quiet, the figure maker (run.make_figures)
  int jobs = 0;    // cases at once; 0: the cores
  // A higher-fidelity run's calibration.json: the report gives how far this
  // run's fits and parameters are from it.
  std::string reference;
};

// Returns the exit code: 0 verified within tolerance, 3 finished but the
// verification missed the tolerance (the report says by how much).
// In an MPI job (calibrate/case_team.hpp) every rank calls it: rank 0 runs
// the stages, the others run the cases it hands out.
int run_calibration_file(const std::string& path, const CalibrateOptions& options);

// Rank 0 of an MPI job that will not call run_calibration_file (its own
// checks refused the command): releases the other ranks, which wait in it.
void stop_worker_ranks();

}  // namespace terron
