// The simulated system and one time step. step() reads as the list of its
// phases (docs/model.md): prescribed motion and servos -> first half of velocity
// Verlet -> neighbours (only past half the skin) -> contact forces ->
// body forces and damping -> second half -> stability check.
#pragma once
#include <string>
#include <vector>

#include "broadphase/neighbour_list.hpp"
#include "contact/contact_model.hpp"
#include "contact/law.hpp"
#include "contact/material.hpp"
#include "core/periodic.hpp"
#include "core/phase_timer.hpp"
#include "core/rng.hpp"
#include "geometry/walls.hpp"
#include "particles/particle_store.hpp"
#include "world/pair_kernels.hpp"
#include "world/tool.hpp"

namespace terron {

// Drives a wall along its normal so that the particles push on it with
// target_force; the speed follows the force error through the wall's contact
// stiffness: v = (gain e + integral_gain sum(e)) / (k_contacts dt), e = F_target - F,
// clamped to max_speed. k is the contact stiffness smoothed (rising over ~20 steps, decaying over
// ~500): with the instantaneous k, steps are long when few grains touch (force low) and short when
// many do, so the mean force settled 4-11 % above the target on a sheared 24 mm box. The integral
// term drives the mean error to zero.
struct Servo {
  Index wall = -1;
  double target_force = 0.0;           // [N], compressive, along the wall's normal
  double gain = 0.1;                   // fraction of the force error closed per step
  double integral_gain = 0.0;          // per step, on the summed error; 0: proportional only
  double max_speed = 0.1;              // [m/s]
  Vec3 fixed_velocity = Vec3::Zero();  // velocity components kept outside the normal
  double error_sum = 0.0;              // [N], state of the integral term
  double stiffness_smoothed = 0.0;     // [N/m], state; 0 until the first contact
};

struct EnergyBreakdown {
  double kinetic_translation = 0, kinetic_rotation = 0, elastic_normal = 0, elastic_tangential = 0,
         gravity_potential = 0;
  double total() const {
    return kinetic_translation + kinetic_rotation + elastic_normal + elastic_tangential +
           gravity_potential;
  }
};

class World {
 public:
  ParticleStore p;
  NeighbourList nl;
  std::vector<Wall> walls;
  std::vector<Material> materials;  // particle and wall materials share one table
  ContactModel model;
  Vec3 gravity = Vec3(0, 0, -9.81);
  double dt = 1e-6;
  double time = 0.0;
  std::int64_t step_count = 0;
  double local_damping = 0.0;  // Cundall's non-viscous damping coefficient
  // The pair law on lanes of pairs where it covers the model (contact/law_batch.hpp);
  // false runs one at a time: the same bits, slower.
  bool lane_law = true;
  // The lane kernel reads particle records (world/pair_kernels.hpp) up to this many
  // particles, the store's arrays above it: written every step, the records pay
  // where they stay in cache (a lab specimen) and cost more than they save where
  // they do not (a 50,000-sphere bed: BENCHMARKS.md). The same bits either way.
  std::size_t pair_records_up_to = kPairRecordsUpTo;
  std::vector<Servo> servos;
  Rng rng;
  PhaseTimer timer;
  bool reorder_on_build = true;
  // Shortcut for a frozen far field: pairs of two fixed particles get no force.
  bool skip_frozen_pairs = false;
  // Periodic axis (tillage: across the bin); positions stay inside it.
  PeriodicAxis periodic;
  // x_j - x_i, through the nearest periodic image.
  Vec3 branch(std::size_t i, std::size_t j) const { return periodic.nearest(p.x[j] - p.x[i]); }

  // Call after particles, walls, materials or the model change.
  void prepare();
  void step();
  void run_steps(std::int64_t n) {
    for (std::int64_t k = 0; k < n; ++k) step();
  }

  // Bonds every listed pair with d < bond_distance_factor (r_i + r_j).
  std::size_t form_bonds();
  // Removes the particles with remove[i] true, keeping all other history.
  void remove_particles(const std::vector<char>& remove);
  // Rebuilds the neighbour list now (after particles were moved by hand).
  void rebuild_neighbours();

  // Stability limit of velocity Verlet for the stiffest single contact and the
  // lightest particle: 2/w_max (sqrt(1+beta^2) - beta), w_max^2 = max k_n/m_eff.
  // Dense packings load a particle through several contacts, so runs use a
  // safety factor well below 1 (default 0.2).
  double critical_time_step() const;

  EnergyBreakdown energy() const;
  std::vector<std::int32_t> coordination() const;  // touching contacts per particle
  std::vector<std::int32_t> intact_bonds() const;
  std::size_t bond_count() const;
  std::size_t contact_count() const { return active_.size(); }
  std::uint64_t state_hash() const;

  const PairConstants& pair_constants(std::uint16_t a, std::uint16_t b) const {
    return pp_table_[a * materials.size() + b];
  }
  const PairConstants& wall_constants(std::uint16_t particle_mat, std::uint16_t wall_mat) const {
    return pw_table_[particle_mat * materials.size() + wall_mat];
  }
  // k_n of a particle pair / particle-wall contact (eq. 3 corrected).
  double pair_kn(std::size_t i, std::size_t j) const;
  double wall_kn(std::size_t i, const Wall& w) const;

  // Diagnostics: step and particle of the last instability, for the error message.
  std::int64_t steps_since_build() const { return step_count - last_build_step_; }

  // ---- Tool meshes (world/tool.hpp; phases in world/tool_forces.cpp) ----
  std::vector<Tool> tools;
  double tool_search_seconds = 0.0;  // wall time spent in tool candidate searches
  double tool_force_seconds = 0.0;   // wall time spent in tool contact forces

  // Per-step buffers of active pairs (kept public for checkpoints and tests).
  std::vector<Index> active_;  // indices into nl of pairs that interact this step
  std::int64_t last_build_step_ = 0;

 private:
  std::vector<PairConstants> pp_table_, pw_table_;
  // A material pair with softening bonds: the four-lane law does not carry their damage.
  bool softening_bonds_ = false;
  double min_radius_ = 0.0;  // cached at each neighbour build
  std::vector<Vec3> pair_force_, pair_torque_i_, pair_torque_j_;
  // The lane kernel's particle records (world/pair_kernels.hpp): written by the
  // first half kick; stale after the step's end and after a neighbour build.
  std::vector<PairRecord> pair_records_;
  bool pair_records_fresh_ = false;
  bool lane_kernel() const { return lane_law && !softening_bonds_; }
  bool use_pair_records() const {
    return lane_kernel() && lane_kernel_covers(model) && p.size() <= pair_records_up_to;
  }
  std::vector<Vec3> wall_force_, wall_torque_;
  std::vector<double> wall_kn_, wall_eta_;
  std::vector<std::vector<Index>> active_per_thread_;
  // Per thread slab of particles, the lowest pair row with a partner in it, for a scatter
  // shared among threads (world/pair_scatter.cpp); found again after each list build.
  std::vector<Index> scatter_first_row_;
  std::size_t scatter_rows_build_ = std::size_t(-1), scatter_rows_particles_ = 0;
  void find_scatter_rows(int threads);
  void scatter_pair_forces();
  double wall_max_displacement() const;
  void build_neighbours(const std::vector<Index>& prev_of_new);
  void build_wall_candidates(const std::vector<Index>& new_of_prev);
  void move_walls_and_servos();
  double first_half_kick_drift();  // returns the largest displacement since the last build
  void compute_pair_forces();
  void compute_wall_forces();
  void second_half_kick();
  void check_stability() const;

  // ---- Tool hooks (tool_forces.cpp) ----
  std::vector<std::vector<ToolContactOut>> tool_scratch_;
  double tool_max_displacement() const;
  void build_tool_candidates(const std::vector<Index>& new_of_prev);
  void move_tools();
  void compute_tool_forces();
};

}  // namespace terron
