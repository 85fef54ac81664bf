// Rigid tools: triangle meshes with a prescribed motion (translation and rotation about a
// reference point, a speed ramp, or a piecewise-linear path of waypoints) that push on the
// particles through the same contact law as walls, and the force and torque the particles
// put on them.
//
// The mesh is stored once in its body frame (ToolShape, shared and immutable, so a World
// stays cheap to copy); only the pose changes as the tool moves. The body frame is the
// tool's placement at time 0, so the pose starts as the identity.
//
// Contact candidates (particles within r + skin of the mesh, with their candidate triangles)
// are found when the neighbour lists are rebuilt; each step evaluates the exact geometry of
// geometry/mesh_contact.hpp on them. Tangential history is keyed by (particle, patch key):
// one smooth patch gives one contact and one spring, which survives a sphere sliding from
// triangle to triangle.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_contact.hpp"
#include "geometry/mesh_search.hpp"

namespace terron {

// Immutable geometry of one tool, in its body frame.
struct ToolShape {
  std::string file;  // where the mesh came from ("" for generated meshes), for messages
  MeshSearchKind search_kind = MeshSearchKind::kGrid;
  MeshReport report;                   // from check_and_repair (empty for generated meshes)
  std::unique_ptr<MeshSearch> search;  // owns the body-frame mesh
  std::unique_ptr<MeshTopology> topo;
  Vec3 centre = Vec3::Zero();  // centre of the body-frame bounding box
  double rho = 0.0;            // largest distance of a vertex from `centre`
  Aabb bounds;

  const TriangleMesh& mesh() const { return search->mesh(); }
};

// Builds the topology and the candidate search; query_radius is the typical r_max + skin.
std::shared_ptr<const ToolShape> make_tool_shape(TriangleMesh mesh, MeshSearchKind kind,
                                                 double query_radius, std::string file = "",
                                                 const MeshReport& report = {});

struct Waypoint {
  double t = 0.0;                // [s] after the motion starts
  Vec3 position = Vec3::Zero();  // of the reference point [m]
};

// A prescribed motion, set from [[tools]] at the start of the run or by a stage.
struct ToolMotion {
  Vec3 velocity = Vec3::Zero();          // of the reference point at full speed [m/s]
  Vec3 angular_velocity = Vec3::Zero();  // about the reference point at full speed [rad/s]
  double ramp_time = 0.0;                // [s]: speeds rise linearly from 0 to full over this time
  // When not empty, the reference point follows these (times after start_time, increasing),
  // starting from start_position, and stops at the last one; `velocity` is then unused.
  std::vector<Waypoint> waypoints;
  double start_time = 0.0;             // [s] of simulated time when the motion was set
  Vec3 start_position = Vec3::Zero();  // reference point at start_time

  // Ramp factor in [0, 1] at simulated time t.
  double ramp(double t) const;
  // Reference point on the waypoint path at simulated time t (waypoints non-empty).
  Vec3 path_position(double t) const;
  // Largest speed of the reference point along the motion (at full ramp).
  double max_linear_speed() const;
};

// A diagnostic, off unless `force` has bins: the reaction on the tool this step, binned by
// where it acts, the contact point's coordinate along `axis` from `origin` (both in the body
// frame), in bins of `bin` metres from 0; points below 0 count in the first bin and beyond the
// last in the last, so the bins always sum to Tool::force. Tillage uses it for the draft's
// distribution up the blade (does it act at the cutting edge or along the face?).
struct ToolForceProfile {
  Vec3 origin = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();  // unit
  double bin = 0.0;           // [m]
  std::vector<Vec3> force;    // [N] per bin, this step
};

// One tool in the World: pose, motion, contact candidates and history, reaction.
struct Tool {
  std::string name;
  std::uint16_t material = 0;  // the interface: soil-metal friction and adhesion, as walls
  std::shared_ptr<const ToolShape> shape;
  Vec3 ref_body = Vec3::Zero();  // reference point in the body frame

  // State (checkpointed). The orientation is a unit quaternion, renormalised every step, so
  // that R stays a rotation however long the run.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Vec3 reference = Vec3::Zero();  // reference point in the world [m]
  ToolMotion motion;
  Vec3 velocity = Vec3::Zero();          // of the reference point over the last step [m/s]
  Vec3 angular_velocity = Vec3::Zero();  // over the last step [rad/s]
  // Pose at the last candidate search: how far the mesh moved since bounds the search error.
  Eigen::Quaterniond orientation_at_build = Eigen::Quaterniond::Identity();
  Vec3 reference_at_build = Vec3::Zero();

  // Candidates, in ascending particle index: cand[q] is a particle, its triangles are
  // cand_tris[tri_start[q] .. tri_start[q+1]). History of the touching contacts of cand[q]:
  // entries hist_start[q] .. hist_start[q+1] of hist_key/hist_shear/hist_flags.
  std::vector<Index> cand, tri_start, cand_tris;
  std::vector<Index> hist_start;
  std::vector<std::uint64_t> hist_key;
  std::vector<Vec3> hist_shear;
  std::vector<std::uint8_t> hist_flags;

  // Reaction of the particles on the tool this step, torque about the reference point.
  Vec3 force = Vec3::Zero();       // [N]
  Vec3 torque = Vec3::Zero();      // [N m]
  std::size_t contacts = 0;        // touching contacts this step
  double energy_normal = 0.0;      // elastic energy in its normal springs this step [J]
  double energy_tangential = 0.0;  // ... and in its tangential springs [J]
  ToolForceProfile profile;        // off (no bins) unless a caller sizes it

  // Derived from orientation and reference (recomputed by update_pose()).
  RigidPose pose;

  void update_pose();
  // Advances the pose over [t, t + dt] along the motion and sets velocity and angular_velocity.
  void advance(double t, double dt);
  // Velocity of the world point x if it is attached to the tool.
  Vec3 point_velocity(const Vec3& x) const {
    return rigid_point_velocity(velocity, angular_velocity, reference, x);
  }
  // Upper bound of how far any point of the mesh moved since the last candidate search.
  double displacement_since_build() const;
  // Bound of the speed of the fastest mesh point under motion m: |v| + |omega| max|x - ref|.
  double fastest_point_speed(const ToolMotion& m) const;
  // World-frame bounding box of the mesh at the current pose.
  Aabb world_bounds() const;
  // Starts motion m at time t (sets start_time and start_position).
  void set_motion(ToolMotion m, double t);
};

// One touching tool contact of one step, as the parallel pass hands it to the serial scatter.
struct ToolContactOut {
  Index q = 0;            // candidate slot (Tool::cand)
  std::uint64_t key = 0;  // history key: patch key, or feature key for a second contact
  Vec3 shear;             // tangential spring after this step
  std::uint8_t flags = 0;
  Vec3 force;             // on the particle [N]
  Vec3 torque;            // on the particle [N m]
  Vec3 rolling;           // rolling torque on the particle (the tool gets the opposite)
  Vec3 point;             // contact point on the surface, world frame
  double energy_n = 0.0;  // elastic energy in the normal spring [J]
  double energy_t = 0.0;  // ... and in the tangential spring [J]
};

// A tool at rest with the body frame equal to the world frame (pose identity at t = 0).
Tool make_tool(std::string name, std::shared_ptr<const ToolShape> shape, std::uint16_t material,
               const Vec3& reference_point);

}  // namespace terron
