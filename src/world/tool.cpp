// Tool shapes, prescribed motion and pose bookkeeping (see tool.hpp). The contact phases
// that use them are World members in tool_forces.cpp.
#include "world/tool.hpp"

#include <algorithm>
#include <cmath>

namespace terron {

std::shared_ptr<const ToolShape> make_tool_shape(TriangleMesh mesh, MeshSearchKind kind,
                                                 double query_radius, std::string file,
                                                 const MeshReport& report) {
  auto s = std::make_shared<ToolShape>();
  s->file = std::move(file);
  s->search_kind = kind;
  s->report = report;
  s->topo = std::make_unique<MeshTopology>(mesh);
  s->bounds = mesh.bounds();
  s->centre = 0.5 * (s->bounds.min + s->bounds.max);
  for (const auto& tri : mesh.triangles)
    for (Index v : tri) s->rho = std::max(s->rho, (mesh.vertices[v] - s->centre).norm());
  s->search = make_mesh_search(kind, std::move(mesh), query_radius);
  return s;
}

double ToolMotion::ramp(double t) const {
  if (!(ramp_time > 0.0)) return 1.0;
  return std::clamp((t - start_time) / ramp_time, 0.0, 1.0);
}

Vec3 ToolMotion::path_position(double t) const {
  const double tau = t - start_time;
  double t0 = 0.0;
  Vec3 p0 = start_position;
  for (const Waypoint& w : waypoints) {
    // A waypoint at t = 0 repeats the start (the reader checks it is the same point).
    if (w.t > t0 && tau < w.t) {
      if (tau <= t0) return p0;
      return p0 + ((tau - t0) / (w.t - t0)) * (w.position - p0);
    }
    t0 = w.t;
    p0 = w.position;
  }
  return p0;  // after the last waypoint the tool stays there
}

double ToolMotion::max_linear_speed() const {
  if (waypoints.empty()) return velocity.norm();
  double vmax = 0.0, t0 = 0.0;
  Vec3 p0 = start_position;
  for (const Waypoint& w : waypoints) {
    if (w.t > t0) vmax = std::max(vmax, (w.position - p0).norm() / (w.t - t0));
    t0 = w.t;
    p0 = w.position;
  }
  return vmax;
}

void Tool::update_pose() {
  pose.R = orientation.toRotationMatrix();
  pose.t = reference - pose.R * ref_body;
}

void Tool::advance(double t, double dt) {
  // The ramp is taken at mid-step so that the distance covered over a step is the integral
  // of the linear ramp over it.
  const double s = motion.ramp(t + 0.5 * dt);
  if (!motion.waypoints.empty()) {
    // Positions come from the path itself, never from summed steps, so the tool is exactly
    // on the path at every step and reaches each waypoint without drift.
    const Vec3 p0 = motion.path_position(t), p1 = motion.path_position(t + dt);
    velocity = (p1 - p0) / dt;
    reference = p1;
  } else {
    velocity = s * motion.velocity;
    reference += velocity * dt;
  }
  angular_velocity = s * motion.angular_velocity;
  const double wn = angular_velocity.norm();
  if (wn > 0.0) {
    orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(wn * dt, angular_velocity / wn)) * orientation;
    orientation.normalize();
  }
  update_pose();
}

double Tool::displacement_since_build() const {
  // A mesh point x moves by (R - R_b)(x - c) + (pose(c) - pose_b(c)); the Frobenius norm
  // bounds the spectral norm of R - R_b, and |x - c| <= rho for every point of the mesh.
  const Mat3 Rb = orientation_at_build.toRotationMatrix();
  const Vec3 tb = reference_at_build - Rb * ref_body;
  const Vec3& c = shape->centre;
  const Vec3 dc = (pose.R * c + pose.t) - (Rb * c + tb);
  return dc.norm() + (pose.R - Rb).norm() * shape->rho;
}

double Tool::fastest_point_speed(const ToolMotion& m) const {
  double arm = 0.0;
  const TriangleMesh& mesh = shape->mesh();
  for (const auto& tri : mesh.triangles)
    for (Index v : tri) arm = std::max(arm, (mesh.vertices[v] - ref_body).norm());
  return m.max_linear_speed() + m.angular_velocity.norm() * arm;
}

Aabb Tool::world_bounds() const {
  const Aabb& b = shape->bounds;
  Aabb w;
  for (int k = 0; k < 8; ++k) {
    const Vec3 corner((k & 1) ? b.max.x() : b.min.x(), (k & 2) ? b.max.y() : b.min.y(),
                      (k & 4) ? b.max.z() : b.min.z());
    const Vec3 x = pose.to_world(corner);
    w.min = k == 0 ? x : Vec3(w.min.cwiseMin(x));
    w.max = k == 0 ? x : Vec3(w.max.cwiseMax(x));
  }
  return w;
}

void Tool::set_motion(ToolMotion m, double t) {
  m.start_time = t;
  m.start_position = reference;
  motion = std::move(m);
}

Tool make_tool(std::string name, std::shared_ptr<const ToolShape> shape, std::uint16_t material,
               const Vec3& reference_point) {
  Tool tool;
  tool.name = std::move(name);
  tool.shape = std::move(shape);
  tool.material = material;
  tool.ref_body = reference_point;
  tool.reference = reference_point;
  tool.reference_at_build = reference_point;
  tool.motion.start_position = reference_point;
  tool.tri_start = {0};
  tool.hist_start = {0};
  tool.update_pose();
  return tool;
}

}  // namespace terron
