#include "run/setup.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include "contact/interface.hpp"
#include "contact/registry.hpp"
#include "core/error.hpp"
#include "core/memory_guard.hpp"
#include "geometry/mesh_load.hpp"
#include "io/scenario_checks.hpp"
#include "io/tool_keys.hpp"
#include "world/tool_build.hpp"

namespace terron {

void generate_hcp(const GeneratorSpec& g, World& w, std::uint32_t first_id) {
  const double R = g.radius_max;  // lattice sphere radius
  const RegionSpec& reg = g.region;
  Vec3 lo, hi;
  if (reg.type == "box") {
    lo = reg.min;
    hi = reg.max;
  } else {
    lo = reg.centre - Vec3(reg.radius, reg.radius, 0);
    hi = reg.centre + Vec3(reg.radius, reg.radius, reg.height);
  }
  auto inside = [&](const Vec3& x) {
    if (reg.type == "box") return (x - lo).minCoeff() >= R && (hi - x).minCoeff() >= R;
    const Vec3 d = x - reg.centre;
    return std::hypot(d.x(), d.y()) <= reg.radius - R && d.z() >= R && d.z() <= reg.height - R;
  };
  const double dz = 2.0 * std::sqrt(6.0) / 3.0 * R, dy = std::sqrt(3.0) * R;
  const int nk = int((hi.z() - lo.z()) / dz) + 1;
  const int nj = int((hi.y() - lo.y()) / dy) + 2;
  const int ni = int((hi.x() - lo.x()) / (2 * R)) + 2;
  std::int64_t made = 0;
  for (int k = 0; k < nk && made < g.count; ++k)
    for (int j = 0; j < nj && made < g.count; ++j)
      for (int i = 0; i < ni && made < g.count; ++i) {
        const Vec3 x = lo + Vec3((2 * i + ((j + k) % 2)) * R, dy * (j + (k % 2) / 3.0), R + k * dz);
        if (!inside(x)) continue;
        const double r = w.rng.uniform(g.radius_min, g.radius_max);
        w.p.add(first_id + std::uint32_t(made), x, r, w.materials[g.material].density, g.material);
        ++made;
      }
  if (made < g.count) {
    std::ostringstream os;
    os << ":" << g.line << ": [[generate]]: the region holds only " << made
       << " lattice sites of radius_max = " << g.radius_max << " m, not count = " << g.count
       << "; make the region taller or the count smaller";
    throw Error(os.str());
  }
}

ToolMotion tool_motion_from(const ToolMotionSpec& m) {
  ToolMotion t;
  t.velocity = m.velocity;
  t.angular_velocity = m.angular_velocity;
  t.ramp_time = m.ramp_time;
  for (const auto& w : m.waypoints) t.waypoints.push_back({w[0], Vec3(w[1], w[2], w[3])});
  return t;
}

void check_tool_speed(const Tool& t, const ToolMotion& m, const World& w,
                      const std::string& where) {
  if (w.p.size() == 0) return;
  // A mesh point that moves more than a tenth of the smallest radius per step pushes into a
  // sphere faster than the contact can resolve (and may skip the candidate search's margin).
  const double rmin = w.p.min_radius(), limit = 0.1 * rmin / w.dt;
  const double speed = t.fastest_point_speed(m);
  if (speed <= limit) return;
  std::ostringstream os;
  os << where << ": tool '" << t.name << "' moves its fastest point at " << speed
     << " m/s (reference point up to " << m.max_linear_speed() << " m/s, rotation "
     << m.angular_velocity.norm() << " rad/s), more than 0.1 r_min per time step = 0.1 x " << rmin
     << " m / " << w.dt << " s = " << limit
     << " m/s; lower the tool's speed or the time step ([simulation] time_step or "
        "safety_factor)";
  throw Error(os.str());
}

void build_tools(const Scenario& s, World& w) {
  const double rmin = w.p.size() ? w.p.min_radius() : 0.0;
  const double query = (w.p.size() ? w.p.max_radius() : 0.0) + w.nl.skin;
  for (const ToolSpec& ts : s.tools) {
    const std::string where =
        s.path + ":" + std::to_string(ts.line) + ": [[tools]] '" + ts.name + "'";
    ToolMesh tm = load_tool_mesh(
        ts.path, MeshTransform::from_euler_deg(ts.scale, ts.rotation_deg, ts.position), where);
    const MeshReport& report = tm.report;
    const double diag = (report.bbox_max - report.bbox_min).norm();
    if (rmin > 0 && (diag < 2 * rmin || diag > 1e4 * rmin))
      std::cerr << "terron: warning: mesh file '" << ts.path << "' (tool '" << ts.name
                << "'): its bounding box diagonal, " << diag << " m, is "
                << (diag < 2 * rmin ? "less than 2" : "more than 10,000")
                << " particle radii (r_min = " << rmin
                << " m): a unit mistake? scale = " << ts.scale
                << " (0.001 converts a file in mm to m)\n";
    Tool t = build_tool(ts.name, std::move(tm), mesh_search_kind(ts.search), query, ts.path,
                        ts.material, ts.reference_point);
    t.set_motion(tool_motion_from(ts.motion), 0.0);
    w.tools.push_back(std::move(t));
  }
}

void build_world(const Scenario& s, World& w) {
  w.materials = s.materials;
  w.model = s.model;
  w.gravity = s.gravity;
  w.rng.reseed(s.seed);
  for (const auto& g : s.generators) {
    try {
      generate_hcp(g, w, std::uint32_t(w.p.size()));
    } catch (const Error& e) {
      throw Error(s.path + e.what());
    }
  }
  for (const auto& ws : s.walls) {
    Wall wall;
    wall.name = ws.name;
    wall.shape = ws.shape == "plane" ? WallShape::plane : WallShape::cylinder;
    wall.origin = ws.point;
    wall.normal = ws.normal;
    wall.u_axis = ws.u_axis;
    wall.half_u = ws.half_u;
    wall.half_v = ws.half_v;
    wall.radius = ws.radius;
    wall.length = ws.length;
    wall.material = ws.material;
    wall.velocity = ws.velocity;
    w.walls.push_back(wall);
  }
  const double rmin = w.p.size() ? w.p.min_radius() : 1e-3;
  w.nl.skin = std::isnan(s.skin) ? 0.4 * rmin : s.skin;
  // A bond may be formed across a gap of (factor - 1)(r_a + r_b); the pair
  // must then be in the neighbour list.
  const double bond_gap = (s.model.bond_distance_factor - 1.0) * 2.0 * w.p.max_radius();
  if (s.model.cohesion == CohesionModel::bond && bond_gap >= w.nl.skin)
    throw Error(s.path + ": [contact] bond_distance_factor = " +
                std::to_string(s.model.bond_distance_factor) + " bonds across gaps up to " +
                std::to_string(bond_gap) + " m, more than [simulation] neighbour_skin = " +
                std::to_string(w.nl.skin) + " m; raise the skin or lower the factor");
  build_tools(s, w);
  w.prepare();
  const double crit = w.critical_time_step();
  if (!std::isnan(s.dt)) {
    if (s.dt > crit) {
      std::ostringstream os;
      os << s.path << ": [simulation] time_step = " << s.dt << " s is above the stability limit "
         << crit << " s (stiffest contact, lightest particle); allowed: time_step < " << crit
         << " s, or leave it out to use safety_factor x " << crit << " s";
      throw Error(os.str());
    }
    w.dt = s.dt;
  } else {
    w.dt = std::isfinite(crit) ? s.safety_factor * crit : 1e-6;
  }
  check_output_intervals(s, w.dt);
  // Every motion the run will use, at full speed, before the run starts. (A stage's path
  // from wherever the tool is at the stage start is checked again at the stage start.)
  for (std::size_t k = 0; k < w.tools.size(); ++k) {
    const ToolSpec& ts = s.tools[k];
    check_tool_speed(w.tools[k], w.tools[k].motion, w, s.path + ":" + std::to_string(ts.line));
    for (const auto& st : s.stages) {
      auto it = st.tool_motion.find(ts.name);
      if (it == st.tool_motion.end()) continue;
      ToolMotion m = tool_motion_from(it->second);
      if (!m.waypoints.empty()) m.start_position = m.waypoints[0].position;
      check_tool_speed(w.tools[k], m, w,
                       s.path + ":" + std::to_string(st.line) + ": stage '" + st.name + "'");
    }
  }
}

DerivedQuantities derive(const Scenario& s, const World& w) {
  DerivedQuantities d;
  d.particles = w.p.size();
  d.critical_dt = w.critical_time_step();
  d.dt = w.dt;
  if (w.p.size() == 0) return d;
  const double rmin = w.p.min_radius(), rmax = w.p.max_radius();
  const PairConstants& pc = w.pair_constants(0, 0);
  auto kn_pair = [&](double a, double b) { return pair_normal_stiffness(pc, s.model.normal, a, b); };
  d.kn_min_pair = kn_pair(rmin, rmin);
  d.kn_max_pair = kn_pair(rmax, rmax);
  std::vector<std::uint16_t> surface_materials;
  for (const auto& wall : w.walls) surface_materials.push_back(wall.material);
  for (const auto& tool : w.tools) surface_materials.push_back(tool.material);
  for (const std::uint16_t mat : surface_materials) {
    const PairConstants& pw = w.wall_constants(0, mat);
    d.kn_max_wall =
        std::max(d.kn_max_wall,
                 surface_normal_stiffness(pw, s.model.normal, rmax));
  }
  d.ks_ratio = pc.ks_ratio;
  const double m = w.materials[0].density * 4.0 / 3.0 * M_PI * rmin * rmin * rmin;
  if (s.model.damping == DampingModel::viscous) {
    d.eta_n = 2 * pc.beta_n * std::sqrt(d.kn_min_pair * m / 2);
    d.eta_s = 2 * pc.beta_s * std::sqrt(d.ks_ratio * d.kn_min_pair * m / 2);
  }
  d.memory_bytes = double(w.p.size()) * kBytesPerParticle;  // as the reader's guard
  return d;
}

std::string format_derived(const Scenario& s, const World& w, const DerivedQuantities& d) {
  std::ostringstream os;
  os << "scenario " << s.name << " (" << s.path << ")\n";
  os << "  particles            " << d.particles << "\n";
  if (d.particles)
    os << "  radius               " << w.p.min_radius() << " .. " << w.p.max_radius() << " m\n";
  os << "  contact model        normal=" << keyword_of(s.model, "normal")
     << " damping=" << keyword_of(s.model, "damping")
     << " tangential=" << keyword_of(s.model, "tangential")
     << " cohesion=" << keyword_of(s.model, "cohesion")
     << " rolling=" << keyword_of(s.model, "rolling") << "\n";
  if (s.model.cohesion == CohesionModel::bond)
    os << "  bonds                distance factor " << s.model.bond_distance_factor
       << ", starts unloaded " << (s.model.bond_starts_unloaded ? "yes" : "no") << ", re-form "
       << (s.model.bond_reform ? "yes" : "no") << "\n";
  os << "  k_n (pair)           " << d.kn_min_pair << " .. " << d.kn_max_pair << " N/m\n";
  os << "  k_n (wall, r_max)    " << d.kn_max_wall << " N/m\n";
  os << "  k_s / k_n            " << d.ks_ratio << "\n";
  os << "  eta_n, eta_s         " << d.eta_n << ", " << d.eta_s << " kg/s (smallest equal pair)\n";
  os << "  critical time step   " << d.critical_dt << " s\n";
  os << "  time step            " << d.dt << " s (" << d.dt / d.critical_dt << " of critical)\n";
  os << "  neighbour skin       " << w.nl.skin << " m\n";
  os << "  walls                " << w.walls.size() << "\n";
  auto point = [](const Vec3& v) {
    std::ostringstream p;
    p << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
    return p.str();
  };
  for (const Tool& t : w.tools) {
    const MeshReport& r = t.shape->report;
    // The fastest mesh point over the [[tools]] motion and every stage's motion of this tool.
    double fastest = t.fastest_point_speed(t.motion);
    for (const auto& st : s.stages)
      if (auto it = st.tool_motion.find(t.name); it != st.tool_motion.end()) {
        ToolMotion m = tool_motion_from(it->second);
        if (!m.waypoints.empty()) m.start_position = m.waypoints[0].position;
        fastest = std::max(fastest, t.fastest_point_speed(m));
      }
    os << "  tool " << t.name << "\n    mesh               " << t.shape->file << ": "
       << t.shape->mesh().num_triangles() << " triangles, bounding box " << point(r.bbox_min)
       << " to " << point(r.bbox_max) << " m, area " << r.area << " m^2, ";
    if (r.closed)
      os << "closed, volume " << r.volume << " m^3";
    else
      os << "open (no volume)";
    os << "\n    repairs            " << r.triangles_in << " triangles read, "
       << r.degenerate_removed << " degenerate and " << r.duplicates_removed
       << " duplicate removed, " << r.vertices_merged << " vertices merged, " << r.flipped
       << " faces flipped, " << r.self_intersections << " self-intersecting pairs"
       << (r.manifold ? "" : ", non-manifold parts split") << "\n    contact search     "
       << (t.shape->search_kind == MeshSearchKind::kFcl ? "fcl" : "grid") << ", fastest point "
       << fastest << " m/s over all motions (limit "
       << (w.p.size() ? 0.1 * w.p.min_radius() / w.dt : 0.0) << " m/s)\n";
  }
  os << "  stages               " << s.stages.size() << ", " << s.total_duration() << " s, about "
     << std::llround(s.total_duration() / d.dt) << " steps\n";
  os << "  memory estimate      " << d.memory_bytes / 1e6 << " MB\n";
  return os.str();
}

double generate_hcp_raising_top(GeneratorSpec& g, World& w, double top,
                                const std::function<void(GeneratorSpec&, double)>& set_top,
                                const std::string& refusal) {
  for (int attempt = 0;; ++attempt) {
    set_top(g, top);
    try {
      World trial = w;
      generate_hcp(g, trial, 0);
      w = std::move(trial);
      return top;
    } catch (const Error&) {
      if (attempt == 8) throw Error(refusal);
      top *= 1.3;
    }
  }
}

}  // namespace terron
