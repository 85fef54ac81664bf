// Where a scenario run stands, beyond the World itself: which stage, when it
// began, and the output counters. Saved in checkpoints with the World.
#pragma once
#include <cstdint>

namespace terron {

struct RunState {
  std::int32_t stage = 0;         // index of the stage being run
  double stage_start_time = 0.0;  // [s]
  std::int64_t stage_start_step = 0;
  std::int32_t stage_actions_done = 0;  // 1 once the stage's start actions were applied
  std::int64_t vtk_frames = 0;          // frames written so far
  double next_vtk_time = 0.0;           // [s]
  double next_history_time = 0.0;       // [s]
  double next_checkpoint_time = 0.0;    // [s]
};

}  // namespace terron
