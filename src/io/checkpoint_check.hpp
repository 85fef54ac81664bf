// A checkpoint's state is checked for non-finite numbers before it replaces
// a world: a NaN position (a hand-edited or corrupted file) would otherwise
// restart into a run that "finishes" at once with NaN results.
#pragma once
#include <string>
#include <vector>

#include "world/run_state.hpp"
#include "world/world.hpp"

namespace terron {

struct CheckpointState {
  const ParticleStore& p;
  const NeighbourList& nl;
  const std::vector<Wall>& walls;
  const std::vector<Tool>& tools;
  const std::vector<Servo>& servos;
  const RunState& rs;
  double dt, time;
  const Vec3& gravity;
};

// Throws terron::Error "checkpoint 'PATH': DATASET ... is not finite (VALUE)".
void check_checkpoint_state(const std::string& path, const CheckpointState& s);

}  // namespace terron
