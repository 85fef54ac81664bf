#include "tillage/tillage_pass.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "core/error.hpp"
#include "core/number_text.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_contact.hpp"
#include "geometry/mesh_load.hpp"
#include "io/tool_keys.hpp"
#include "io/vtk_writer.hpp"
#include "run/progress_meter.hpp"
#include "world/tool_build.hpp"

namespace fs = std::filesystem;

namespace terron {

namespace {

constexpr double kG = 9.81;

double dmean_of(const TillageSpec& t) { return t.soil.radius_min + t.soil.radius_max; }

// Parity of the crossings of a ray from p along +z: inside a closed mesh when odd.
bool inside_closed_mesh(const TriangleMesh& m, const Vec3& p) {
  int crossings = 0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    const Vec3 &a = m.corner(t, 0), &b = m.corner(t, 1), &c = m.corner(t, 2);
    // Barycentric test in the xy projection, then the height of the crossing.
    const double d = (b.y() - c.y()) * (a.x() - c.x()) + (c.x() - b.x()) * (a.y() - c.y());
    if (std::abs(d) < 1e-300) continue;
    const double l1 = ((b.y() - c.y()) * (p.x() - c.x()) + (c.x() - b.x()) * (p.y() - c.y())) / d;
    const double l2 = ((c.y() - a.y()) * (p.x() - c.x()) + (a.x() - c.x()) * (p.y() - c.y())) / d;
    const double l3 = 1 - l1 - l2;
    if (l1 < 0 || l2 < 0 || l3 < 0) continue;
    if (l1 * a.z() + l2 * b.z() + l3 * c.z() > p.z()) ++crossings;
  }
  return crossings % 2 == 1;
}

double distance_to_mesh(const TriangleMesh& m, const Vec3& p) {
  double best = INFINITY;
  for (std::size_t t = 0; t < m.num_triangles(); ++t)
    best = std::min(
        best,
        (closest_point_on_triangle(p, m.corner(t, 0), m.corner(t, 1), m.corner(t, 2)).point - p)
            .norm());
  return best;
}

// Surface height (top of the highest grain) per y strip, over grains with x in [x0, x1].
std::vector<double> surface_by_strip(const World& w, double x0, double x1, double W, int strips) {
  std::vector<double> top(strips, 0.0);
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    const Vec3& x = w.p.x[i];
    if (x.x() < x0 || x.x() > x1) continue;
    const int k = std::clamp(int((x.y() + 0.5 * W) / W * strips), 0, strips - 1);
    top[k] = std::max(top[k], x.z() + w.p.r[i]);
  }
  return top;
}

// Over the samples in [from, to], of which there are at least 2 (check_steady_window).
void mean_std(const std::vector<ForceSample>& f, double from, double to, double ForceSample::*field,
              double& mean, double& sd) {
  double s = 0, s2 = 0;
  std::size_t n = 0;
  for (const auto& x : f)
    if (x.distance >= from && x.distance <= to) s += x.*field, s2 += x.*field * x.*field, ++n;
  mean = s / double(n);
  sd = std::sqrt(std::max(0.0, (s2 - n * mean * mean) / double(n - 1)));
}

// A mean and spread need 2 samples at least: a window with fewer would give a
// draft of 0 N (or a spread of 0) that looks like a result. The window is
// the file's choice, so the refusal names its keys.
void check_steady_window(const TillageSpec& t, const std::vector<ForceSample>& f, double from,
                         double to, double record_every) {
  std::size_t n = 0;
  for (const auto& x : f) n += x.distance >= from && x.distance <= to;
  if (n >= 2) return;
  std::ostringstream os;
  os << t.path << ": [output] steady_from = " << t.steady_from << " with [tool] distance = "
     << t.distance << " m leaves a steady window of " << from << " to " << to
     << " m of travel holding " << n << " force sample" << (n == 1 ? "" : "s") << " (one every "
     << record_every << " m); expected at least 2 for the mean and spread: lower [output] "
     << "steady_from or lengthen [tool] distance";
  throw Error(os.str());
}

}  // namespace

void check_tool_in_period(const Aabb& tool, double width, double reach, const std::string& path) {
  // A grain meets only the tool itself, never its image across the period:
  // so the tool either covers the whole width with a grain's reach to spare,
  // or keeps that reach clear of both edges.
  const double h = 0.5 * width;
  const bool spans = tool.min.y() <= -h - reach && tool.max.y() >= h + reach;
  const bool clear = tool.min.y() >= -h + reach && tool.max.y() <= h - reach;
  if (spans || clear) return;
  std::ostringstream os;
  os << path << ": with [bin] sides = \"periodic\" the tool must span the bin's " << width
     << " m width and a grain radius (" << reach
     << " m) more on each side, or stand that far clear "
     << "of both edges; it spans y = " << tool.min.y() << " to " << tool.max.y() << " m";
  throw Error(os.str());
}

WedgeResult tillage_reference(const TillageSpec& t, double bulk_density, double speed,
                              bool measured_bed) {
  SoilProperties s;
  s.unit_weight = bulk_density * kG;
  s.cohesion = measured_bed ? t.soil.bed_cohesion : t.soil.macro_cohesion;
  s.friction_angle_deg =
      measured_bed ? t.soil.bed_friction_angle_deg : t.soil.macro_friction_angle_deg;
  s.adhesion = t.soil.adhesion;
  s.soil_metal_friction_deg = t.soil.soil_metal_friction_deg;
  BladeGeometry g;
  g.rake_angle_deg = t.rake_angle_deg;
  g.depth = t.working_depth;
  g.width = t.tool_width;
  return t.tool_kind == "tine" ? narrow_tine_draft(s, g, speed) : wide_blade_draft(s, g, speed);
}

namespace {

// The height of the tool's cutting edge: the lowest of its front-most
// vertices (those within 1e-6 of its length of the largest x). For a raked
// plate that is the edge of its front face, above the heel behind it; for a
// vertical one the lower front corner; for a sweep its nose.
double cutting_edge_z(const TriangleMesh& mesh) {
  const Aabb b = mesh.bounds();
  const double tol = 1e-6 * (b.max - b.min).norm();
  double z = b.max.z();
  for (const Vec3& v : mesh.vertices)
    if (v.x() >= b.max.x() - tol) z = std::min(z, v.z());
  return z;
}

// The tool rotated to its rake, the point depth_at names at the working
// depth, front at start_x and centred across the bin; a tool width of 0
// becomes the mesh's.
ToolMesh place_tool_mesh(TillageSpec& t, const World& w, const SoilBinReport& bin,
                         TillageResult& res) {
  const Vec3 rot(0, t.rotate_for_rake ? t.rake_angle_deg - 90.0 : 0.0, 0);
  ToolMesh tm =
      load_tool_mesh(t.mesh_path, MeshTransform::from_euler_deg(t.mesh_scale, rot, Vec3::Zero()));
  const Aabb b0 = tm.mesh.bounds();
  const double edge = cutting_edge_z(tm.mesh);
  const double at = t.depth_at == "cutting_edge" ? edge : b0.min.z();
  const Vec3 shift(t.start_x - b0.max.x(), -0.5 * (b0.min.y() + b0.max.y()),
                   bin.surface_z - t.working_depth - at);
  for (auto& v : tm.mesh.vertices) v += shift;
  res.cutting_edge_depth = bin.surface_z - (edge + shift.z());
  res.lowest_point_depth = bin.surface_z - (b0.min.z() + shift.z());
  // The file's check holds for the point placed at the working depth; the
  // heel of a raked plate lies deeper than its cutting edge. The floor is z = 0.
  const double clearance = b0.min.z() + shift.z(), diameter = 2 * w.p.max_radius();
  if (clearance < diameter)
    throw Error(t.mesh_path + ": placed with its " + t.depth_at + " at working_depth " +
                number_text(t.working_depth) + " m, the tool's lowest point is " +
                number_text(res.lowest_point_depth) + " m deep and " + number_text(clearance) +
                " m above the bin's floor: expected at least one particle diameter (" +
                number_text(diameter) + " m); lower working_depth or deepen soil_depth");
  if (t.tool_width <= 0) t.tool_width = std::min(t.bin_width, b0.max.y() - b0.min.y());
  if (t.periodic_sides)
    check_tool_in_period(tm.mesh.bounds(), t.bin_width, w.p.max_radius(), t.mesh_path);
  return tm;
}

// Grains where the tool stands at the start are removed: it is placed, not pushed in.
std::size_t remove_grains_in_tool(World& w, const TriangleMesh& mesh) {
  std::vector<char> remove(w.p.size(), 0);
  const Aabb bb = mesh.bounds();
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    const Vec3& x = w.p.x[i];
    const double r = w.p.r[i];
    if ((x.array() < bb.min.array() - r).any() || (x.array() > bb.max.array() + r).any()) continue;
    if (distance_to_mesh(mesh, x) < r || inside_closed_mesh(mesh, x)) remove[i] = 1;
  }
  std::size_t n = 0;
  for (char c : remove) n += c;
  w.remove_particles(remove);
  return n;
}

// The tool at its place, moving along +x at the pass's speed.
void mount_tool(World& w, const TillageSpec& t, ToolMesh tm, const SoilBinReport& bin) {
  const double query = w.p.max_radius() + w.nl.skin;
  Tool tool = build_tool("tool", std::move(tm), mesh_search_kind(t.tool_search), query, t.mesh_path,
                         kBinTool, Vec3(t.start_x, 0, bin.surface_z - t.working_depth));
  ToolMotion motion;
  motion.velocity = Vec3(t.speed, 0, 0);
  motion.ramp_time = t.ramp_time;
  tool.set_motion(motion, w.time);
  w.tools = {tool};
}

// The tool's force profile (ToolForceProfile) by height above its cutting edge at edge_z, one
// bin per `bin` metres up to the tool's top: the body frame is the world's at placement.
void enable_force_profile(Tool& tool, double edge_z, double top_z, double bin) {
  tool.profile.origin = Vec3(0, 0, edge_z);
  tool.profile.axis = Vec3::UnitZ();
  tool.profile.bin = bin;
  tool.profile.force.assign(std::size_t(std::ceil((top_z - edge_z) / bin)) + 1, Vec3::Zero());
}

// The force profile summed over the steady window's steps.
struct ProfileAccumulator {
  double from, to;  // m of travel
  std::vector<Vec3> sum;
  std::size_t steps = 0;

  void add(const Tool& tl, double d) {
    if (d < from || d > to) return;
    sum.resize(tl.profile.force.size(), Vec3::Zero());
    for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += tl.profile.force[k];
    ++steps;
  }
  void store(TillageResult& res, double bin) const {
    res.profile_bin = bin;
    res.profile.clear();
    for (const Vec3& f : sum) {
      const Vec3 m = f / double(std::max<std::size_t>(steps, 1));
      res.profile.push_back({-m.x(), m.z(), m.y()});
    }
  }
};

// Anchored grains by id (rebuilds re-sort the grains); see anchored_base.
std::vector<char> anchor_base(World& w, const TillageSpec& t, std::size_t& anchored_count) {
  std::vector<char> anchored(*std::max_element(w.p.id.begin(), w.p.id.end()) + 1, 0);
  if (t.anchored_base)
    for (std::size_t i = 0; i < w.p.size(); ++i)
      if (w.p.x[i].z() - w.p.r[i] < 0.5 * dmean_of(t)) {
        anchored[w.p.id[i]] = 1;
        w.p.set_mobility(i, Mobility::fixed);
        ++anchored_count;
      }
  return anchored;
}

// The active window follows the tool; returns the share of grains it froze.
// Measured from the tool's ends: a raked blade reaches far behind its edge,
// and a frozen (immovable) grain under it would be crushed.
double follow_active_window(World& w, const TillageSpec& t, const std::vector<char>& anchored) {
  const Aabb tb = w.tools[0].world_bounds();
  std::size_t frozen = 0;
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    const double x = w.p.x[i].x();
    const bool freeze = (t.active_behind > 0 && x < tb.min.x() - t.active_behind) ||
                        (t.active_ahead > 0 && x > tb.max.x() + t.active_ahead);
    const Mobility want = freeze || anchored[w.p.id[i]] ? Mobility::fixed : Mobility::free;
    if (w.p.mobility[i] != want) w.p.set_mobility(i, want);
    frozen += freeze && !anchored[w.p.id[i]];
  }
  return double(frozen) / double(w.p.size());
}

// The steady window, in m of travel: from steady_from of the distance to its end.
std::pair<double, double> steady_window(const TillageSpec& t) {
  return {t.steady_from * t.distance, t.distance};
}

// Tool forces averaged over the steps between records (one every record_every m of travel).
struct ForceRecorder {
  double record_every, next_record = 0;
  Vec3 f_sum = Vec3::Zero(), m_sum = Vec3::Zero();
  std::size_t n_sum = 0, c_sum = 0;

  void add(const Tool& tl, double time, double d, std::vector<ForceSample>& out) {
    f_sum += tl.force;
    m_sum += tl.torque;
    c_sum += tl.contacts;
    ++n_sum;
    if (d < next_record) return;
    const Vec3 f = f_sum / double(n_sum), m = m_sum / double(n_sum);
    out.push_back({time, d, -f.x(), f.z(), f.y(), m, c_sum / n_sum});
    f_sum.setZero(), m_sum.setZero(), n_sum = c_sum = 0;
    next_record += record_every;
  }
};

// The x range over which the furrow is read: behind the tool at the end,
// away from where it started.
std::pair<double, double> furrow_range(const TillageSpec& t, const Aabb& tool_at_start) {
  const double tool_length = tool_at_start.max.x() - tool_at_start.min.x();
  double fx0 = t.start_x + 0.25 * t.distance,
         fx1 = t.start_x + t.distance - tool_length - dmean_of(t);
  if (fx1 <= fx0) fx0 = t.start_x, fx1 = t.start_x + 0.5 * t.distance;
  return {fx0, fx1};
}

// Drives the tool over the distance, recording forces; returns the mean
// frozen share of the active window.
double drive_tool(World& w, const TillageSpec& t, const std::vector<char>& anchored,
                  VtkSeriesWriter* vtk, bool quiet,
                  const std::function<void(const World&)>& on_step, double record_every,
                  TillageResult& res) {
  const double x0 = w.tools[0].reference.x();
  double next_vtk = 0, frozen_sum = 0;
  std::size_t frozen_n = 0;
  ForceRecorder rec{record_every};
  const auto [from, to] = steady_window(t);
  ProfileAccumulator profile{from, to, {}};
  ProgressMeter meter;
  if (!quiet) meter = ProgressMeter("pass", 5.0);
  if (vtk && t.vtk_every > 0) write_vtk_frame(*vtk, w), next_vtk = t.vtk_every;
  for (;;) {
    const double travelled = w.tools[0].reference.x() - x0;
    if (travelled >= t.distance) break;
    // Updated every 50 steps, well within a grain's travel at the tool's speed.
    if (w.skip_frozen_pairs && w.step_count % 50 == 0) {
      frozen_sum += follow_active_window(w, t, anchored);
      ++frozen_n;
    }
    w.step();
    ++res.steps;
    if (on_step) on_step(w);
    const double d = w.tools[0].reference.x() - x0;
    rec.add(w.tools[0], w.time, d, res.forces);
    profile.add(w.tools[0], d);
    if (vtk && t.vtk_every > 0 && d >= next_vtk) write_vtk_frame(*vtk, w), next_vtk += t.vtk_every;
    meter.update(d / t.distance, res.steps, [&] {
      char text[64];
      std::snprintf(text, sizeof text, " (%.3f of %.3f m)", d, t.distance);
      return std::string(text);
    });
  }
  if (vtk && t.vtk_every > 0) write_vtk_frame(*vtk, w);
  profile.store(res, w.tools[0].profile.bin);
  return frozen_n ? frozen_sum / double(frozen_n) : 0.0;
}

// Steady-state means and spreads of the forces over the window.
void steady_forces(const TillageSpec& t, double record_every, TillageResult& res) {
  std::tie(res.window_from, res.window_to) = steady_window(t);
  check_steady_window(t, res.forces, res.window_from, res.window_to, record_every);
  mean_std(res.forces, res.window_from, res.window_to, &ForceSample::draft, res.draft_mean,
           res.draft_std);
  mean_std(res.forces, res.window_from, res.window_to, &ForceSample::vertical, res.vertical_mean,
           res.vertical_std);
  mean_std(res.forces, res.window_from, res.window_to, &ForceSample::side, res.side_mean,
           res.side_std);
  auto window = [&](double ForceSample::*field) {
    std::vector<double> x;
    for (const auto& f : res.forces)
      if (f.distance >= res.window_from && f.distance <= res.window_to) x.push_back(f.*field);
    return x;
  };
  auto blocked = [&](double ForceSample::*field) { return blocked_mean(window(field)); };
  res.draft_blocked = blocked(&ForceSample::draft);
  res.draft_halves = halves_check(window(&ForceSample::draft));
  res.vertical_blocked = blocked(&ForceSample::vertical);
  res.side_blocked = blocked(&ForceSample::side);
}

// Disturbed soil: grains that moved more than a mean diameter, as bulk volume.
double disturbed_volume(const World& w, const TillageSpec& t, const std::vector<Vec3>& x_start,
                        double porosity) {
  const double dmean = t.soil.radius_min + t.soil.radius_max;
  double moved_solid = 0;
  for (std::size_t i = 0; i < w.p.size(); ++i)
    if (w.periodic.nearest(w.p.x[i] - x_start[w.p.id[i]]).norm() > dmean)
      moved_solid += 4.0 / 3.0 * M_PI * std::pow(w.p.r[i], 3);
  return moved_solid / std::max(1e-9, 1.0 - porosity);
}

}  // namespace

TillageResult run_tillage_pass(const TillageSpec& spec, World w, const SoilBinReport& bin,
                               VtkSeriesWriter* vtk, bool quiet,
                               const std::function<void(const World&)>& on_step) {
  const auto t_start = std::chrono::steady_clock::now();
  TillageSpec t = spec;
  TillageResult res;
  // The pass's strengths (the bin may have been made for others).
  w.materials[kBinSoil].cohesion = t.soil.particles.cohesion;
  w.materials[kBinSoil].tensile_strength = t.soil.particles.tensile_strength;
  w.materials[kBinSoil].friction_angle_deg = t.soil.particles.friction_angle_deg;

  ToolMesh tm = place_tool_mesh(t, w, bin, res);
  const Aabb tool_at_start = tm.mesh.bounds();
  res.removed_at_start = remove_grains_in_tool(w, tm.mesh);
  mount_tool(w, t, std::move(tm), bin);
  enable_force_profile(w.tools[0], bin.surface_z - res.cutting_edge_depth, tool_at_start.max.z(),
                       t.soil.radius_max);
  const std::vector<char> anchored = anchor_base(w, t, res.anchored);
  w.skip_frozen_pairs = res.anchored > 0 || t.active_behind > 0 || t.active_ahead > 0;
  w.prepare();
  w.dt = std::min(w.dt, t.safety_factor * w.critical_time_step());
  res.particles = w.p.size();
  // Start positions by id: rebuilds re-sort the grains.
  std::vector<Vec3> x_start(*std::max_element(w.p.id.begin(), w.p.id.end()) + 1, Vec3::Zero());
  for (std::size_t i = 0; i < w.p.size(); ++i) x_start[w.p.id[i]] = w.p.x[i];
  const int strips = std::max(4, int(t.bin_width / (2 * t.soil.radius_max)));
  const auto [fx0, fx1] = furrow_range(t, tool_at_start);
  const std::vector<double> before = surface_by_strip(w, fx0, fx1, t.bin_width, strips);

  const double record_every = std::max(0.5 * t.soil.radius_min, 2e-4);  // m of travel
  res.frozen_fraction = drive_tool(w, t, anchored, vtk, quiet, on_step, record_every, res);
  steady_forces(t, record_every, res);
  res.disturbed_volume = disturbed_volume(w, t, x_start, bin.porosity);
  const std::vector<double> after = surface_by_strip(w, fx0, fx1, t.bin_width, strips);
  for (int k = 0; k < strips; ++k)
    res.furrow.push_back(
        {-0.5 * t.bin_width + (k + 0.5) * t.bin_width / strips, before[k], after[k]});
  res.furrow_from = fx0;
  res.furrow_to = fx1;
  res.tool_width = t.tool_width;
  res.reference = tillage_reference(t, bin.bulk_density, t.speed);
  if (t.soil.bed_measured)
    res.reference_measured_bed = tillage_reference(t, bin.bulk_density, t.speed, true);
  for (double v : t.reference_speeds)
    res.reference_by_speed.push_back({v, tillage_reference(t, bin.bulk_density, v)});
  res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

}  // namespace terron
