// Builds a World from a Scenario: materials, contact model, generated
// particles, walls, skin and the time step (validated against the stability
// limit).
#pragma once
#include <functional>
#include <string>

#include "io/scenario.hpp"
#include "world/world.hpp"

namespace terron {

struct DerivedQuantities {
  double kn_min_pair = 0, kn_max_pair = 0, kn_max_wall = 0;  // N/m
  double ks_ratio = 0;
  double eta_n = 0, eta_s = 0;  // kg/s, for the smallest equal pair
  double critical_dt = 0, dt = 0;
  std::size_t particles = 0;
  double memory_bytes = 0;
};

void build_world(const Scenario& s, World& w);
// Seeds on a hexagonal close-packed lattice of spacing 2 r_max inside the
// region, bottom layer first, radii uniform in [r_min, r_max].
void generate_hcp(const GeneratorSpec& g, World& w, std::uint32_t first_id);
// Seeds g into w, raising the region's top (set_top(g, top)) by 1.3x after each
// attempt whose lattice has too few sites (narrow containers hold fewer per
// layer), up to 8 times; returns the top used. A failed attempt leaves w as it was.
double generate_hcp_raising_top(GeneratorSpec& g, World& w, double top,
                                const std::function<void(GeneratorSpec&, double)>& set_top,
                                const std::string& refusal);
// Loads, checks and places every [[tools]] mesh (after the particles and the skin are known;
// warns on stderr when a mesh's size suggests a unit mistake).
void build_tools(const Scenario& s, World& w);
ToolMotion tool_motion_from(const ToolMotionSpec& m);
// Refuses (Error naming `where`, the tool, its speed and the limit) a motion whose fastest
// mesh point moves more than 0.1 r_min per step.
void check_tool_speed(const Tool& t, const ToolMotion& m, const World& w, const std::string& where);
DerivedQuantities derive(const Scenario& s, const World& w);
std::string format_derived(const Scenario& s, const World& w, const DerivedQuantities& d);

}  // namespace terron
