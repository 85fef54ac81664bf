// Everything one run needs, as read from a scenario file (TOML). Plain data:
// reading (scenario_reader.cpp) and building the World (run/setup.cpp) are
// separate so each can be tested alone. SI units; keys name any other unit.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "contact/contact_model.hpp"
#include "contact/material.hpp"
#include "core/types.hpp"

namespace terron {

struct RegionSpec {
  std::string type = "box";                     // "box" or "cylinder" (axis along z)
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  // box
  Vec3 centre = Vec3::Zero();                   // cylinder: centre of its base
  double radius = 0, height = 0;                // cylinder
};

struct GeneratorSpec {
  std::string method = "hcp";  // seeds on a hexagonal close-packed lattice
  RegionSpec region;
  std::int64_t count = 0;
  double radius_min = 0, radius_max = 0;  // radii uniform in [min, max]
  std::uint16_t material = 0;
  int line = 0;
};

struct WallSpec {
  std::string name;
  std::string shape = "plane";  // "plane" or "cylinder"
  Vec3 point = Vec3::Zero();    // plane point, or cylinder base centre
  Vec3 normal = Vec3::UnitZ();  // plane normal toward the particles, or cylinder axis
  Vec3 u_axis = Vec3::UnitX();
  double half_u = INFINITY, half_v = INFINITY;
  double radius = 0, length = INFINITY;
  std::uint16_t material = 0;
  Vec3 velocity = Vec3::Zero();
  int line = 0;
};

// A prescribed tool motion ([[tools]] or a stage's tool_motion).
struct ToolMotionSpec {
  Vec3 velocity = Vec3::Zero();                  // m/s, of the reference point
  Vec3 angular_velocity = Vec3::Zero();          // rad/s (the file gives deg/s)
  double ramp_time = 0;                          // s
  std::vector<std::array<double, 4>> waypoints;  // [t (s after the motion starts), x, y, z]
  int line = 0;
};

struct ToolSpec {
  std::string name;
  std::string mesh;                  // the `mesh` key, as written in the scenario
  std::string path;                  // resolved against the scenario file's folder
  double scale = 1.0;                // file units to m (0.001 for a file in mm)
  Vec3 rotation_deg = Vec3::Zero();  // about x, then y, then z (degrees)
  Vec3 position = Vec3::Zero();      // m, where the file's origin goes
  std::uint16_t material = 0;
  Vec3 reference_point = Vec3::Zero();  // m, world, at t = 0 (default: position)
  std::string search = "grid";          // "grid" or "fcl"
  ToolMotionSpec motion;
  int line = 0;
};

struct ServoSpec {
  std::string wall;
  double pressure = NAN;  // Pa, on the wall's area (give pressure or force)
  double force = NAN;     // N
  double gain = 0.1;
  double max_speed = 0.05;       // m/s
  Vec3 velocity = Vec3::Zero();  // motion kept outside the wall's normal
};

struct StageSpec {
  std::string name;
  double duration = 0;                        // s, upper bound of the stage
  double end_when_kinetic_ratio_below = NAN;  // KE / sum(m |g| r): "at rest" criterion
  double min_duration = 0;                    // s, before the criterion is checked
  double local_damping = 0;
  std::map<std::string, Vec3> wall_velocity;          // wall name -> velocity [m/s]
  std::map<std::string, ToolMotionSpec> tool_motion;  // tool name -> motion from the stage start
  std::vector<ServoSpec> servos;
  std::vector<std::string> remove_walls;
  bool form_bonds = false;  // at the start of the stage
  double trim_above = NAN;  // m: remove particles whose centre is above this z
  int line = 0;
};

struct OutputSpec {
  double vtk_interval = 0;         // s, 0 = only the first and last frames
  double history_interval = 0;     // s, 0 = every 100 steps
  double checkpoint_interval = 0;  // s, 0 = only at the end
};

struct Scenario {
  std::string path;  // file it came from, for messages
  std::string name;
  std::uint64_t seed = 1;
  std::uint64_t hash = 0;  // of the file's bytes; checkpoints carry it
  Vec3 gravity = Vec3(0, 0, -9.81);
  double skin = NAN;  // m; default 0.4 r_min
  double dt = NAN;    // s; default safety_factor * critical
  double safety_factor = 0.2;
  std::vector<Material> materials;
  std::map<std::string, std::uint16_t> material_index;
  ContactModel model;
  std::vector<GeneratorSpec> generators;
  std::vector<WallSpec> walls;
  std::vector<ToolSpec> tools;
  std::vector<StageSpec> stages;
  OutputSpec output;
  double total_duration() const {
    double t = 0;
    for (const auto& s : stages) t += s.duration;
    return t;
  }
};

class StrictTable;
// The [contact] table reader, shared with the lab, tillage and calibration
// files (a material's reader is io/material_io.hpp).
void read_contact_model(StrictTable& t, ContactModel& model);

Scenario read_scenario(const std::string& path);
Scenario parse_scenario(const std::string& text, const std::string& path_for_messages);

}  // namespace terron
