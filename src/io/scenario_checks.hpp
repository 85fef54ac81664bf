// Checks of a scenario that span several entries (generators against each
// other and the machine's memory, output intervals against the time step),
// made before anything is allocated or run.
#pragma once
#include <vector>

#include "io/scenario.hpp"
#include "io/strict_toml.hpp"

namespace terron {

// Output intervals (s) below this write a file at nearly every step.
constexpr double kMinOutputInterval = 1e-9;

// At least one generator; their counts fit in memory; no two regions overlap
// (particles would be seeded inside each other, and the run would then blow
// up, blamed on the time step).
void check_generators(StrictTable& top, std::vector<StrictTable>& tables,
                      const std::vector<GeneratorSpec>& generators);

// Refuses an [output] interval > 0 shorter than the run's time step dt, and
// stages that would take more than kMaxSteps steps of dt (a run that cannot
// end, whose step count does not even fit the progress display).
constexpr double kMaxSteps = 1e12;
void check_output_intervals(const Scenario& s, double dt);

}  // namespace terron
