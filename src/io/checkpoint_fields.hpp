// What a checkpoint holds (layout in checkpoint.hpp): one field list per checkpointed
// type, run with FieldWriter to save and with FieldReader to load (checkpoint_archive.hpp),
// so that a field is added, renamed or retyped in one line that serves both. The order of
// the lines is the order of the datasets in the file, which tests/behaviour_hashes.json
// pins: add new fields where they do not move existing ones (a new file layout needs a
// new kCheckpointFormatVersion and a reader for the old one).
//
// Each list takes the object as T& or const T& (the writer's), so it names members only.
#pragma once
#include <cstdint>
#include <string>

#include "io/checkpoint_archive.hpp"
#include "world/run_state.hpp"
#include "world/world.hpp"

namespace terron::checkpoint_io {

static_assert(sizeof(Mobility) == 1 && sizeof(WallShape) <= sizeof(std::int32_t));

template <class Ar, class P>
void particle_fields(Ar& ar, P& p) {
  ar.group("/particles");
  ar.field("/particles/id", p.id);
  ar.field("/particles/x", p.x);  // [m]
  ar.field("/particles/v", p.v);  // [m/s]
  ar.field("/particles/w", p.w);  // [rad/s]
  // f and t too: the next step's first half-kick uses the previous step's forces.
  ar.field("/particles/f", p.f);  // [N]
  ar.field("/particles/t", p.t);  // [N m]
  ar.field("/particles/r", p.r);  // [m]
  ar.field("/particles/m", p.m);  // [kg]
  ar.field("/particles/inv_m", p.inv_m);
  ar.field("/particles/inv_I", p.inv_I);
  ar.field("/particles/material", p.material);
  ar.field("/particles/mobility", as<std::uint8_t>(p.mobility));
}

// Pairs with their contact history (tangential springs, bonds).
template <class Ar, class N>
void neighbour_fields(Ar& ar, N& nl) {
  ar.group("/neighbours");
  ar.field("/neighbours/pi", nl.pi);
  ar.field("/neighbours/pj", nl.pj);
  ar.field("/neighbours/shear", nl.history.shear);
  ar.field("/neighbours/flags", nl.history.flags);
  ar.field("/neighbours/delta0", nl.history.delta0);
  // Files from before the softening bond lack it (their bonds were all intact: the
  // reader then sets zeros, checkpoint.cpp).
  if (ar.has("/neighbours/bond_damage"))
    ar.field("/neighbours/bond_damage", nl.history.bond_damage);
  // x_ref decides when the list is next rebuilt, hence which pairs exist later.
  ar.field("/neighbours/x_ref", nl.x_ref);
  ar.field("/neighbours/skin", nl.skin);
  ar.field("/neighbours/builds", as<std::uint64_t>(nl.builds));
  ar.field("/neighbours/bonds_lost_to_stretch", as<std::uint64_t>(nl.bonds_lost_to_stretch));
}

// The World's own state: clock, body forces, random generator.
template <class Ar, class W>
void world_fields(Ar& ar, W& w) {
  ar.group("/world");
  ar.field("/world/dt", w.dt);      // [s]
  ar.field("/world/time", w.time);  // [s]
  ar.field("/world/step_count", w.step_count);
  ar.field("/world/local_damping", w.local_damping);
  ar.field("/world/gravity", w.gravity);  // [m/s^2]
  ar.field("/world/last_build_step", w.last_build_step_);
  ar.field("/world/reorder_on_build", as<std::uint8_t>(w.reorder_on_build));
  ar.field("/world/rng_state", w.rng.state);
  // Recomputed by every step; kept so that contact_count() is right straight after a load.
  ar.field("/world/active", w.active_);
}

// One row per servo. The reader is given as many rows as /servos/wall has.
template <class Ar, class S>
void servo_fields(Ar& ar, S& servos) {
  ar.group("/servos");
  // Files written before the servo had an integral term lack these: proportional servos.
  if (ar.has("/servos/integral_gain")) {
    ar.column("/servos/integral_gain", servos, &Servo::integral_gain);
    ar.column("/servos/error_sum", servos, &Servo::error_sum);                    // [N]
    ar.column("/servos/stiffness_smoothed", servos, &Servo::stiffness_smoothed);  // [N/m]
  }
  ar.column("/servos/wall", servos, &Servo::wall);
  ar.column("/servos/target_force", servos, &Servo::target_force);  // [N]
  ar.column("/servos/gain", servos, &Servo::gain);
  ar.column("/servos/max_speed", servos, &Servo::max_speed);  // [m/s]
  ar.column("/servos/fixed_velocity", servos, &Servo::fixed_velocity);
}

// The walls' state; which walls exist (and their names) comes from the scenario.
template <class Ar, class Walls>
void wall_fields(Ar& ar, Walls& walls) {
  ar.group("/walls");
  ar.count("/walls/count", walls, "walls");
  for (std::size_t k = 0; k < walls.size(); ++k) {
    auto& wall = walls[k];
    const std::string g = "/walls/" + std::to_string(k);
    ar.group(g);
    ar.identity(g + "/name", wall.name, "wall " + std::to_string(k));
    ar.field(g + "/shape", as<std::int32_t>(wall.shape));
    ar.field(g + "/origin", wall.origin);
    ar.field(g + "/normal", wall.normal);
    ar.field(g + "/u_axis", wall.u_axis);
    ar.field(g + "/half_u", wall.half_u);
    ar.field(g + "/half_v", wall.half_v);
    ar.field(g + "/radius", wall.radius);
    ar.field(g + "/length", wall.length);
    ar.field(g + "/material", wall.material);
    ar.field(g + "/active", as<std::uint8_t>(wall.active));
    ar.field(g + "/velocity", wall.velocity);
    // force, contact_stiffness and contact_damping drive the servos at the start of the next step.
    ar.field(g + "/force", wall.force);
    ar.field(g + "/contact_stiffness", wall.contact_stiffness);
    // Files from before the servo knew the dashpot lack it: the servo then
    // takes the springs alone for one step.
    if (ar.has(g + "/contact_damping")) ar.field(g + "/contact_damping", wall.contact_damping);
    ar.field(g + "/displacement_since_build", wall.displacement_since_build);
    ar.field(g + "/cand", wall.cand);
    ar.field(g + "/shear", wall.shear);
    ar.field(g + "/flags", wall.flags);
  }
}

// Tools (format version 2): pose, motion, candidates and history. The mesh itself comes
// from the scenario, like a wall's shape.
template <class Ar, class Tools>
void tool_fields(Ar& ar, Tools& tools) {
  ar.group("/tools");
  ar.count("/tools/count", tools, "tools");
  for (std::size_t k = 0; k < tools.size(); ++k) {
    auto& t = tools[k];
    const std::string g = "/tools/" + std::to_string(k);
    ar.group(g);
    ar.identity(g + "/name", t.name, "tool " + std::to_string(k));
    ar.field(g + "/orientation", t.orientation);
    ar.field(g + "/reference", t.reference);
    ar.field(g + "/orientation_at_build", t.orientation_at_build);
    ar.field(g + "/reference_at_build", t.reference_at_build);
    ar.field(g + "/velocity", t.velocity);
    ar.field(g + "/angular_velocity", t.angular_velocity);
    ar.field(g + "/force", t.force);
    ar.field(g + "/torque", t.torque);
    ar.field(g + "/contacts", as<std::uint64_t>(t.contacts));
    ar.values(g + "/energy", t.energy_normal, t.energy_tangential);  // [J]
    ar.field(g + "/motion_velocity", t.motion.velocity);
    ar.field(g + "/motion_angular_velocity", t.motion.angular_velocity);
    ar.field(g + "/motion_ramp_time", t.motion.ramp_time);
    ar.field(g + "/motion_start_time", t.motion.start_time);
    ar.field(g + "/motion_start_position", t.motion.start_position);
    ar.field(g + "/motion_waypoints", t.motion.waypoints);
    ar.field(g + "/cand", t.cand);
    ar.field(g + "/tri_start", t.tri_start);
    ar.field(g + "/cand_tris", t.cand_tris);
    ar.field(g + "/hist_start", t.hist_start);
    ar.field(g + "/hist_key", t.hist_key);
    ar.field(g + "/hist_shear", t.hist_shear);
    ar.field(g + "/hist_flags", t.hist_flags);
  }
}

template <class Ar, class R>
void run_state_fields(Ar& ar, R& rs) {
  ar.group("/run_state");
  ar.field("/run_state/stage", rs.stage);
  ar.field("/run_state/stage_start_time", rs.stage_start_time);
  ar.field("/run_state/stage_start_step", rs.stage_start_step);
  ar.field("/run_state/stage_actions_done", rs.stage_actions_done);
  ar.field("/run_state/vtk_frames", rs.vtk_frames);
  ar.field("/run_state/next_vtk_time", rs.next_vtk_time);
  ar.field("/run_state/next_history_time", rs.next_history_time);
  ar.field("/run_state/next_checkpoint_time", rs.next_checkpoint_time);
}

}  // namespace terron::checkpoint_io
