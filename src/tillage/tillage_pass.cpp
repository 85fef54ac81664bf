#include "tillage/tillage_pass.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_contact.hpp"
#include "geometry/mesh_load.hpp"
#include "io/vtk_writer.hpp"
#include "run/progress_meter.hpp"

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

void mean_std(const std::vector<ForceSample>& f, double from, double to, double ForceSample::*field,
              double& mean, double& sd) {
  double s = 0, s2 = 0;
  std::size_t n = 0;
  for (const auto& x : f)
    if (x.distance >= from && x.distance <= to) s += x.*field, s2 += x.*field * x.*field, ++n;
  mean = n ? s / double(n) : 0.0;
  sd = n > 1 ? std::sqrt(std::max(0.0, (s2 - n * mean * mean) / double(n - 1))) : 0.0;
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

WedgeResult tillage_reference(const TillageSpec& t, double bulk_density, double speed) {
  SoilProperties s;
  s.unit_weight = bulk_density * kG;
  s.cohesion = t.soil.macro_cohesion;
  s.friction_angle_deg = t.soil.macro_friction_angle_deg;
  s.adhesion = t.soil.adhesion;
  s.soil_metal_friction_deg = t.soil.soil_metal_friction_deg;
  BladeGeometry g;
  g.rake_angle_deg = t.rake_angle_deg;
  g.depth = t.working_depth;
  g.width = t.tool_width;
  return t.tool_kind == "tine" ? narrow_tine_draft(s, g, speed) : wide_blade_draft(s, g, speed);
}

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

  // The tool: rotated to its rake, lowest point at the working depth, front at start_x.
  const Vec3 rot(0, t.rotate_for_rake ? t.rake_angle_deg - 90.0 : 0.0, 0);
  TriangleMesh mesh =
      load_mesh(t.mesh_path, MeshTransform::from_euler_deg(t.mesh_scale, rot, Vec3::Zero()));
  const MeshReport report = check_and_repair(mesh);
  const Aabb b0 = mesh.bounds();
  const Vec3 shift(t.start_x - b0.max.x(), -0.5 * (b0.min.y() + b0.max.y()),
                   bin.surface_z - t.working_depth - b0.min.z());
  for (auto& v : mesh.vertices) v += shift;
  if (t.tool_width <= 0) t.tool_width = std::min(t.bin_width, b0.max.y() - b0.min.y());
  if (t.periodic_sides)
    check_tool_in_period(mesh.bounds(), t.bin_width, w.p.max_radius(), t.mesh_path);
  // Grains where the tool stands at the start are removed: it is placed, not pushed in.
  std::vector<char> remove(w.p.size(), 0);
  const Aabb bb = mesh.bounds();
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    const Vec3& x = w.p.x[i];
    const double r = w.p.r[i];
    if ((x.array() < bb.min.array() - r).any() || (x.array() > bb.max.array() + r).any()) continue;
    if (distance_to_mesh(mesh, x) < r || inside_closed_mesh(mesh, x)) remove[i] = 1;
  }
  for (char c : remove) res.removed_at_start += c;
  w.remove_particles(remove);
  const double query = w.p.max_radius() + w.nl.skin;
  Tool tool = make_tool(
      "tool", make_tool_shape(std::move(mesh), MeshSearchKind::kGrid, query, t.mesh_path, report),
      kBinTool, Vec3(t.start_x, 0, bin.surface_z - t.working_depth));
  ToolMotion motion;
  motion.velocity = Vec3(t.speed, 0, 0);
  motion.ramp_time = t.ramp_time;
  tool.set_motion(motion, w.time);
  w.tools = {tool};
  // Anchored grains by id (rebuilds re-sort the grains); see anchored_base.
  std::vector<char> anchored(*std::max_element(w.p.id.begin(), w.p.id.end()) + 1, 0);
  if (t.anchored_base)
    for (std::size_t i = 0; i < w.p.size(); ++i)
      if (w.p.x[i].z() - w.p.r[i] < 0.5 * dmean_of(t)) {
        anchored[w.p.id[i]] = 1;
        w.p.set_mobility(i, Mobility::fixed);
        ++res.anchored;
      }
  w.skip_frozen_pairs = res.anchored > 0 || t.active_behind > 0 || t.active_ahead > 0;
  w.prepare();
  w.dt = std::min(w.dt, t.safety_factor * w.critical_time_step());
  res.particles = w.p.size();
  // Start positions by id: rebuilds re-sort the grains.
  std::vector<Vec3> x_start(*std::max_element(w.p.id.begin(), w.p.id.end()) + 1, Vec3::Zero());
  for (std::size_t i = 0; i < w.p.size(); ++i) x_start[w.p.id[i]] = w.p.x[i];
  const int strips = std::max(4, int(t.bin_width / (2 * t.soil.radius_max)));
  // The furrow is read behind the tool at the end, away from where it started.
  const double tool_length = bb.max.x() - bb.min.x();
  double fx0 = t.start_x + 0.25 * t.distance,
         fx1 = t.start_x + t.distance - tool_length - dmean_of(t);
  if (fx1 <= fx0) fx0 = t.start_x, fx1 = t.start_x + 0.5 * t.distance;
  const std::vector<double> before = surface_by_strip(w, fx0, fx1, t.bin_width, strips);

  const double x0 = w.tools[0].reference.x();
  const double record_every = std::max(0.5 * t.soil.radius_min, 2e-4);  // m of travel
  double next_record = 0, next_vtk = 0, frozen_sum = 0;
  std::size_t frozen_n = 0;
  Vec3 f_sum = Vec3::Zero(), m_sum = Vec3::Zero();
  std::size_t n_sum = 0, c_sum = 0;
  ProgressMeter meter;
  if (!quiet) meter = ProgressMeter("pass", 5.0);
  if (vtk && t.vtk_every > 0) write_vtk_frame(*vtk, w), next_vtk = t.vtk_every;
  for (;;) {
    const double travelled = w.tools[0].reference.x() - x0;
    if (travelled >= t.distance) break;
    // The active window follows the tool (updated every 50 steps, well
    // within a grain's travel at the tool's speed).
    if (w.skip_frozen_pairs && w.step_count % 50 == 0) {
      // Measured from the tool's ends: a raked blade reaches far behind
      // its edge, and a frozen (immovable) grain under it would be crushed.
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
      frozen_sum += double(frozen) / double(w.p.size());
      ++frozen_n;
    }
    w.step();
    ++res.steps;
    if (on_step) on_step(w);
    const Tool& tl = w.tools[0];
    f_sum += tl.force;
    m_sum += tl.torque;
    c_sum += tl.contacts;
    ++n_sum;
    const double d = tl.reference.x() - x0;
    if (d >= next_record) {
      const Vec3 f = f_sum / double(n_sum), m = m_sum / double(n_sum);
      res.forces.push_back({w.time, d, -f.x(), f.z(), f.y(), m, c_sum / n_sum});
      f_sum.setZero(), m_sum.setZero(), n_sum = c_sum = 0;
      next_record += record_every;
    }
    if (vtk && t.vtk_every > 0 && d >= next_vtk) write_vtk_frame(*vtk, w), next_vtk += t.vtk_every;
    meter.update(d / t.distance, res.steps, [&] {
      char text[64];
      std::snprintf(text, sizeof text, " (%.3f of %.3f m)", d, t.distance);
      return std::string(text);
    });
  }
  if (vtk && t.vtk_every > 0) write_vtk_frame(*vtk, w);
  res.window_from = t.steady_from * t.distance;
  res.window_to = t.distance;
  mean_std(res.forces, res.window_from, res.window_to, &ForceSample::draft, res.draft_mean,
           res.draft_std);
  mean_std(res.forces, res.window_from, res.window_to, &ForceSample::vertical, res.vertical_mean,
           res.vertical_std);
  mean_std(res.forces, res.window_from, res.window_to, &ForceSample::side, res.side_mean,
           res.side_std);
  res.frozen_fraction = frozen_n ? frozen_sum / double(frozen_n) : 0.0;

  // Disturbed soil: grains that moved more than a mean diameter, as bulk volume.
  const double dmean = t.soil.radius_min + t.soil.radius_max;
  double moved_solid = 0;
  for (std::size_t i = 0; i < w.p.size(); ++i)
    if (w.periodic.nearest(w.p.x[i] - x_start[w.p.id[i]]).norm() > dmean)
      moved_solid += 4.0 / 3.0 * M_PI * std::pow(w.p.r[i], 3);
  res.disturbed_volume = moved_solid / std::max(1e-9, 1.0 - bin.porosity);
  const std::vector<double> after = surface_by_strip(w, fx0, fx1, t.bin_width, strips);
  for (int k = 0; k < strips; ++k)
    res.furrow.push_back(
        {-0.5 * t.bin_width + (k + 0.5) * t.bin_width / strips, before[k], after[k]});
  res.furrow_from = fx0;
  res.furrow_to = fx1;
  res.tool_width = t.tool_width;
  res.reference = tillage_reference(t, bin.bulk_density, t.speed);
  for (double v : t.reference_speeds)
    res.reference_by_speed.push_back({v, tillage_reference(t, bin.bulk_density, v)});
  res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

}  // namespace terron
