// One tool pass through a soil bin: the tool (a triangle mesh) placed with its
// lowest point at the working depth and its front at start_x, moved along +x
// at the travel speed; the soil's force on it against time and distance, the
// steady-state mean and spread, the surface and furrow after the pass, the
// disturbed volume, and the analytical draft of the wedge models beside it.
#pragma once
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/block_average.hpp"
#include "run/runner.hpp"
#include "tillage/soil_bin.hpp"
#include "tillage/soil_wedge.hpp"

namespace terron {

struct ForceSample {
  double time, distance;         // s, m of travel
  double draft, vertical, side;  // N: -Fx (resists travel), Fz (up), Fy
  Vec3 torque;                   // N m about the tool's reference point
  std::size_t contacts;
};

struct TillageResult {
  std::vector<ForceSample> forces;
  double draft_mean = 0, draft_std = 0, vertical_mean = 0, vertical_std = 0, side_mean = 0,
         side_std = 0;
  double window_from = 0, window_to = 0;  // m of travel of the steady-state window
  // The steady means' standard errors by block averages (core/block_average.hpp):
  // the force samples are correlated over a failure cycle, so sd/sqrt(n) would understate them.
  BlockedMean draft_blocked, vertical_blocked, side_blocked;
  HalvesCheck draft_halves;               // one steady state over the window, or a change within it
  WedgeResult reference;                  // analytical, at the travel speed
  WedgeResult reference_measured_bed;     // the same for the bed's measured phi and c, if given
  std::vector<std::pair<double, WedgeResult>> reference_by_speed;
  double disturbed_volume = 0;  // m^3 of bulk soil whose grains moved > one mean diameter
  std::vector<std::array<double, 3>>
      furrow;                             // y, surface before, after: highest grain top per strip
  double furrow_from = 0, furrow_to = 0;  // x range of the furrow cross-section [m]
  double wall_seconds = 0;
  std::int64_t steps = 0;
  std::size_t particles = 0, removed_at_start = 0;
  std::size_t anchored = 0;    // grains of the bottom layer held fixed
  double frozen_fraction = 0;  // mean share of grains frozen by the active window
  double tool_width = 0;       // m, as used by the reference
  // m below the surface where the tool was placed: its cutting edge and its lowest point.
  double cutting_edge_depth = 0, lowest_point_depth = 0;
  // Where the steady force acts: its mean over the window by the contact point's height
  // above the cutting edge, in bins of profile_bin (one grain radius) from the edge up; the
  // first bin also holds what acts below the edge. Per bin: draft, vertical, side [N].
  double profile_bin = 0;
  std::vector<std::array<double, 3>> profile;
};

// The analytical reference of the spec's tool in its soil at a speed: for the
// soil's macro properties, or (measured_bed) the bed's measured ones.
WedgeResult tillage_reference(const TillageSpec& spec, double bulk_density, double speed,
                              bool measured_bed = false);
// Periodic sides: throws terron::Error naming the mesh unless the tool's box
// spans the width (centred on y = 0) plus `reach` each side, or stays `reach`
// clear of both edges.
void check_tool_in_period(const Aabb& tool_bounds, double width, double reach,
                          const std::string& mesh_path);

// Runs the pass on a copy of bin; vtk (may be null) gets the frames;
// on_step (may be empty) sees the world after every step, for tests.
TillageResult run_tillage_pass(const TillageSpec& spec, World bin, const SoilBinReport& bin_report,
                               VtkSeriesWriter* vtk, bool quiet,
                               const std::function<void(const World&)>& on_step = {});

// terron run FILE for a tillage file: bin (cached in <out>/../beds), pass,
// forces.csv, summary.json, furrow.csv, forces.png, VTK series.
int run_tillage_file(const std::string& path, const RunOptions& options);

}  // namespace terron
