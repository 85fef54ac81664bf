// HDF5 checkpoints of a run: every dynamic quantity of the World (particles,
// neighbour list with contact history, walls, servos, random generator, clock)
// and the RunState, stored as raw bits so that a run restarted from a
// checkpoint reaches the same bits as one that was never interrupted.
//
// What the scenario defines (materials, contact model, which walls exist) is
// not stored: the loader rebuilds it from the scenario and the checkpoint
// records the scenario's hash so that a checkpoint is never applied to a
// different scenario.
//
// File layout (format version 2; version 1 had no /tools and is still read for scenarios
// without tools), for h5dump and other tools; the field lists in checkpoint_fields.hpp write
// and read it, in this order:
//   /                  attributes program = "terron", format_version, scenario_hash
//   /particles/        id x v w f t r m inv_m inv_I material mobility   (n or n x 3)
//   /neighbours/       pi pj shear flags delta0 bond_damage (absent from files written before
//                      the softening bond) x_ref skin builds bonds_lost_to_stretch
//   /world/            dt time step_count local_damping gravity last_build_step
//                      reorder_on_build rng_state active
//   /servos/           integral_gain error_sum stiffness_smoothed (absent from files written
//                      before the servo had an integral term) wall target_force gain
//                      max_speed fixed_velocity   (one row per servo)
//   /walls/count, /walls/<k>/  name shape origin normal u_axis half_u half_v radius length
//                      material active velocity force contact_stiffness contact_damping
//                      (absent from files written before the servo knew the dashpot)
//                      displacement_since_build cand shear flags
//   /tools/count, /tools/<k>/  name orientation (quaternion x y z w) reference
//                      orientation_at_build reference_at_build velocity angular_velocity
//                      force torque contacts energy motion_velocity motion_angular_velocity
//                      motion_ramp_time motion_start_time motion_start_position
//                      motion_waypoints (n x 4: t x y z) cand tri_start cand_tris
//                      hist_start hist_key hist_shear hist_flags
//   /run_state/        one scalar per RunState field
#pragma once
#include <cstdint>
#include <string>

#include "world/run_state.hpp"
#include "world/world.hpp"

namespace terron {

// Version of the layout above; files with a newer version are refused.
constexpr std::int32_t kCheckpointFormatVersion = 2;

// Writes atomically: to path + ".tmp<pid>", then rename over path, so an interrupted
// write never replaces the last good checkpoint. Throws terron::Error (naming
// the file) when the file cannot be written; the old checkpoint is then untouched.
void save_checkpoint(const std::string& path, const World& w, const RunState& rs,
                     std::uint64_t scenario_hash);

// Restores w and rs in place. w must already be set up from the same scenario
// (materials, model, walls by name, and prepare() called so that the material
// pair tables exist): the file restores every dynamic quantity. Refuses with
// terron::Error (message names the file and the reason): not an HDF5 file /
// truncated / unreadable; a missing dataset (named); a checkpoint from another
// scenario (scenario_hash differs); wall or tool count or names that differ; a format
// version newer than this program's. On any refusal w and rs are left unchanged.
void load_checkpoint(const std::string& path, World& w, RunState& rs,
                     std::uint64_t expected_scenario_hash);

}  // namespace terron
