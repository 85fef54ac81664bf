// Tillage files (`terron run FILE` with `till = "name"`): a soil bin of
// calibrated soil, a tool mesh, a pass (depth, speed, distance), and the
// shortcuts that make a pass affordable. Checked before anything runs.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "contact/contact_model.hpp"
#include "contact/material.hpp"
#include "core/types.hpp"

namespace terron {

struct TillageSoil {
  Material particles;                     // micro parameters (from calibration.json or explicit)
  double radius_min = 0, radius_max = 0;  // m, this scene's particle size
  double bulk_density = 0;                // kg/m^3 wanted in the bin; 0: as deposited
  // The grains' friction while the bin settles [deg]; < 0: the particles' own.
  // A soil file gives the one its calibration's specimens were made with, so
  // that the bed is packed as the soil was measured (the packing sets the
  // unconfined strength 2.6x, BENCHMARKS.md).
  double deposition_friction_deg = -1;
  double macro_friction_angle_deg = 0, macro_cohesion = 0;  // for the analytical reference
  double adhesion = 0, soil_metal_friction_deg = 0;         // tool interface
  std::string source;                                       // "calibration.json path" or "explicit"
  // What the macro properties are: measured on the delivered soil, the
  // calibration's target (a soil file from before they were measured), or
  // given in the file; and the calibration's status ("" when explicit).
  std::string macro_properties_are, calibration_status;
  // The bed's own macro properties, measured on its grains by the virtual
  // direct shear test (tools/bench/bed_soil/), when the file gives them: the
  // reference is then also computed for them (like for like with the DEM bed).
  bool bed_measured = false;
  double bed_friction_angle_deg = 0, bed_cohesion = 0;
  std::string bed_measured_by;  // what measured them (the file's words)
};

struct TillageSpec {
  std::string name, path;
  std::uint64_t seed = 1;
  TillageSoil soil;
  ContactModel model;
  // Bin: x along travel in [0, length], y in [-width/2, width/2], soil from z = 0 to depth.
  double bin_length = 0, bin_width = 0, soil_depth = 0;
  bool frictionless_sides = true;  // plane strain: a mirror, as periodic sides are for a wide blade
  // No side walls: y is periodic over the bin's width (a tool either spans it
  // or stands clear of its edges; a narrow one is then a row of tools).
  bool periodic_sides = false;
  double settle_kinetic_ratio = 1e-4, local_damping = 0.4, safety_factor = 0.2;
  // The bottom layer of grains (bottom within a mean radius of the floor) is
  // held fixed during a pass: the ground the bin stands for continues below
  // it. Without it a bonded bed is one light block that the tool lifts and
  // throws whole (measured: draft falls to ~0 N after 15 mm of travel).
  bool anchored_base = true;
  bool progress = false;  // show the bin's deposition on stderr (not part of the bin's hash)
  // Tool
  std::string mesh_path;            // resolved against the file's folder
  double mesh_scale = 0.001;        // file units to m
  std::string tool_search = "grid";  // candidate search: "grid" or "fcl"
  std::string tool_kind = "blade";  // "blade" (wide, 2-D reference) or "tine" (McKyes-Ali)
  double rake_angle_deg = 90;       // from the horizontal
  bool rotate_for_rake = true;      // the mesh is the vertical flat blade; rotate it to the rake
  double tool_width = 0;            // m, for the reference
  double working_depth = 0;         // m below the soil surface, of the point depth_at names
  // Which point of the tool is at working_depth: "cutting_edge" (the lowest of
  // its front-most vertices, the edge that cuts; the wedge model's depth) or
  // "lowest_point" (its lowest vertex: for a raked plate the heel, below the edge).
  std::string depth_at = "cutting_edge";
  double speed = 1.0;               // m/s
  double distance = 0;              // m of travel
  double start_x = 0;               // m, where the cutting edge starts
  double ramp_time = 0.02;          // s to full speed
  // The mesh as checked when the file was read (tillage_tool_check.hpp).
  std::string tool_mesh_check;  // the repairs and measures, for terron check
  std::size_t tool_triangles = 0;
  double tool_mesh_width = 0;  // m across the bin; the reference's width when width = 0
  // Results
  double steady_from = 0.4;              // fraction of the distance after which the mean is taken
  double vtk_every = 0.02;               // m of travel between VTK frames; 0: none
  std::vector<double> reference_speeds;  // m/s, analytical draft against speed
  std::vector<double> speed_study;       // m/s: further DEM passes on the same bed (no VTK)
  // Beds the pass at the file's speed runs on (seeds seed, seed + 1, ...; the first is the
  // bed of the VTK series and the speed study): the draft's mean over them and its standard
  // error from their spread (tillage/mean_over_beds.hpp).
  int beds = 1;
  // Shortcuts
  double active_behind = 0;  // m; > 0: particles further behind the tool are frozen
  double active_ahead = 0;   // m; > 0: particles further ahead are frozen
};

TillageSpec read_tillage_file(const std::string& path);
std::string describe_tillage(const TillageSpec& spec);

}  // namespace terron
