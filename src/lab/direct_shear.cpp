#include "lab/direct_shear.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "lab/specimen.hpp"
#include "run/progress_meter.hpp"
#include "run/runner.hpp"

namespace terron {

double circle_overlap_area(double R, double d) {
  d = std::abs(d);
  if (d >= 2 * R) return 0.0;
  return 2 * R * R * std::acos(d / (2 * R)) - 0.5 * d * std::sqrt(4 * R * R - d * d);
}

ShearPoint shear_point(double displacement, double shear_force, double normal_force, double R,
                       double platen_rise) {
  ShearPoint p;
  p.displacement = displacement;
  p.shear_force = shear_force;
  p.normal_force = normal_force;
  p.area = circle_overlap_area(R, displacement);
  p.shear_stress = shear_force / p.area;
  p.normal_stress = normal_force / p.area;
  p.platen_rise = platen_rise;
  return p;
}

WindowPeak peak_of_window_means(const std::vector<double>& x, const std::vector<double>& y,
                                double window) {
  if (x.size() != y.size() || x.empty()) throw Error("peak of a curve: no points");
  // Points are recorded once the displacement passes each multiple of the
  // recording interval, so they sit up to a step's travel (~1e-8 m) past it:
  // a window edge that falls on a point must not include or drop it by that
  // jitter (it did: 8 or 9 points of 0.2 mm in a 1.6 mm window, up to 6 % on
  // the peak). A quarter of the mean spacing decides it the same way every time.
  const double spacing = x.size() > 1 ? (x.back() - x.front()) / double(x.size() - 1) : 0.0;
  const double tol = std::max(1e-9 * std::max(window, std::abs(x.back())), 0.25 * spacing);
  if (x.back() - x.front() + tol < window)
    throw Error("peak of a curve: the window (" + std::to_string(window) +
                " m) is longer than the curve (" + std::to_string(x.back() - x.front()) + " m)");
  WindowPeak best;
  best.value = -std::numeric_limits<double>::infinity();
  best.centre = x.front();
  for (std::size_t i = 0; i < x.size() && x[i] + window <= x.back() + tol; ++i) {
    double sum = 0;
    std::size_t j = i;
    for (; j < x.size() && x[j] <= x[i] + window + tol; ++j) sum += y[j];
    const double mean = sum / double(j - i);
    if (mean > best.value) best = {mean, x[i] + 0.5 * window, i, j};
  }
  return best;
}

double peak_of_moving_mean(const std::vector<double>& x, const std::vector<double>& y,
                           double window, double* at) {
  const WindowPeak p = peak_of_window_means(x, y, window);
  if (at) *at = p.centre;
  return p.value;
}

double mean_over(const std::vector<double>& y, const WindowPeak& p) {
  double sum = 0;
  for (std::size_t i = p.first; i < p.last; ++i) sum += y[i];
  return p.last > p.first ? sum / double(p.last - p.first) : 0.0;
}

namespace {

// The specimen's mould becomes the two halves of the box; flanges at the
// shear plane and a platen on top complete it, in the order of ShearBoxWall.
void build_shear_box(World& w, double R, double half) {
  const std::uint16_t steel = w.walls[ShearBoxWall::lower_box].material;
  double top = 0;
  const double rmax = w.p.max_radius();
  for (std::size_t i = 0; i < w.p.size(); ++i) top = std::max(top, w.p.x[i].z() + w.p.r[i]);
  Wall& lower = w.walls[ShearBoxWall::lower_box];
  lower.name = "lower_box";
  lower.length = half;
  Wall upper = lower;
  upper.name = "upper_box";
  upper.origin = Vec3(0, 0, half);
  upper.length = top - half + 4 * rmax;
  upper.cand.clear(), upper.shear.clear(), upper.flags.clear();
  // The flanges only stop grains from leaving the box at the shear plane; they
  // are frictionless so that the apparatus adds no shear force of its own.
  Material smooth = w.materials[steel];
  smooth.name = "frictionless_flange";
  smooth.friction_angle_deg = 0.0;
  smooth.cohesion = 0.0;
  w.materials.push_back(smooth);
  const std::uint16_t smooth_id = std::uint16_t(w.materials.size() - 1);
  Wall lower_flange;  // holds upper-half grains that overhang the lower half
  lower_flange.name = "lower_flange";
  lower_flange.origin = Vec3(0, 0, half);
  lower_flange.normal = Vec3::UnitZ();
  lower_flange.hole_radius = R;
  lower_flange.material = smooth_id;
  Wall upper_flange = lower_flange;  // holds lower-half grains that overhang the upper half
  upper_flange.name = "upper_flange";
  upper_flange.normal = -Vec3::UnitZ();
  Wall platen;
  platen.name = "platen";
  platen.origin = Vec3(0, 0, top + 0.05 * rmax);
  platen.normal = -Vec3::UnitZ();
  platen.material = steel;
  w.walls.resize(ShearBoxWall::upper_box);
  w.walls.push_back(upper);
  w.walls.push_back(lower_flange);
  w.walls.push_back(upper_flange);
  w.walls.push_back(platen);
  w.prepare();
  w.local_damping = 0.0;
}

// Consolidate: proportional servo until the platen force, averaged over 200
// steps, is within 5 % of the target (the approach would wind the integral
// up), then PI until three such averages in a row are within 1 % and the
// grains are at rest (in translation).
void consolidate(World& w, const DirectShearSpec& spec, DirectShearResult& res) {
  const double target = w.servos[0].target_force;
  const double t0 = w.time;
  const std::int64_t steps_at_start = w.step_count;
  int settled_windows = 0;
  // Consolidation ends when the pressure settles, which cannot be foreseen:
  // the fraction is of the longest it may take, with the pressure error beside it.
  ProgressMeter meter;
  if (spec.progress)
    meter = ProgressMeter("consolidation at " +
                          std::to_string(int(std::lround(spec.normal_pressure / 1e3))) + " kPa");
  double err = 1.0;
  while (w.time - t0 < spec.consolidation_max_time && settled_windows < 3) {
    meter.update((w.time - t0) / spec.consolidation_max_time, w.step_count - steps_at_start, [&] {
      char b[64];
      std::snprintf(b, sizeof b, " of the longest, pressure off %.1f %%", 100 * err);
      return std::string(b);
    });
    double sum = 0;
    for (int k = 0; k < 200; ++k) {
      w.step();
      sum += w.walls[ShearBoxWall::platen].force.z();
    }
    err = std::abs(sum / 200 - target) / target;
    if (err < 0.05) w.servos[0].integral_gain = spec.servo_integral_gain;
    // At rest in translation: one grain spinning at ~660 rad/s between the
    // frictionless platen and grains of phi_mu 0.1 deg (which barely slow it)
    // held the whole kinetic ratio at 3e-2 and the test ran to the limit.
    settled_windows = err < 0.01 && translational_kinetic_ratio(w) < 1e-4 ? settled_windows + 1 : 0;
  }
  res.consolidation_seconds = w.time - t0;
  res.consolidation_steps = w.step_count - steps_at_start;
}

double mean_diameter(const World& w) {
  double d = 0;
  for (double r : w.p.r) d += 2 * r;
  return d / double(std::max<std::size_t>(1, w.p.size()));
}

// Shear at constant speed to the shear distance. Forces are averaged over
// each recording interval: single steps see the rattle of individual
// contacts, not the load the specimen carries. The shear force is what the
// lower half (base, wall, flange) takes; the normal force is the platen's.
void shear(World& w, double R, double H, const DirectShearSpec& spec, DirectShearResult& res) {
  const double full_area = M_PI * R * R, target = w.servos[0].target_force;
  const Vec3 v(spec.shear_velocity, 0, 0);
  w.walls[ShearBoxWall::upper_box].velocity = v;
  w.walls[ShearBoxWall::upper_flange].velocity = v;
  w.servos[0].fixed_velocity = v;
  const double z0 = w.walls[ShearBoxWall::platen].origin.z();
  const double x0 = w.walls[ShearBoxWall::upper_box].origin.x();
  const double rho = w.materials[0].density, dmean = mean_diameter(w);
  double next = 0.0, sum_n = 0, inertial_sum = 0, f_shear_sum = 0, n_sum = 0;
  std::size_t inertial_n = 0;
  int n_steps = 0;
  ProgressMeter meter;
  if (spec.progress)
    meter = ProgressMeter("direct shear at " +
                          std::to_string(int(std::lround(spec.normal_pressure / 1e3))) + " kPa");
  for (;;) {
    w.step();
    const double disp = w.walls[ShearBoxWall::upper_box].origin.x() - x0;
    meter.update(disp / spec.shear_distance, ++res.shear_steps);
    f_shear_sum += w.walls[ShearBoxWall::base].force.x() +
                   w.walls[ShearBoxWall::lower_box].force.x() +
                   w.walls[ShearBoxWall::lower_flange].force.x();
    n_sum += w.walls[ShearBoxWall::platen].force.z();
    ++n_steps;
    if (disp + 1e-15 >= next || disp >= spec.shear_distance) {
      const double n = n_sum / n_steps;
      if (disp > 0.05 * spec.shear_distance)  // after the servo caught up with the start of shear
        res.normal_pressure_max_deviation =
            std::max(res.normal_pressure_max_deviation, std::abs(n - target) / target);
      res.curve.push_back(shear_point(disp, f_shear_sum / n_steps, n, R,
                                      w.walls[ShearBoxWall::platen].origin.z() - z0));
      f_shear_sum = n_sum = 0;
      n_steps = 0;
      const EnergyBreakdown e = w.energy();
      const double elastic = e.elastic_normal + e.elastic_tangential;
      if (elastic > 0)
        res.kinetic_to_elastic_max = std::max(
            res.kinetic_to_elastic_max, (e.kinetic_translation + e.kinetic_rotation) / elastic);
      if (res.curve.size() > 1) {  // the first point is a single step's force
        sum_n += n / full_area;
        inertial_sum += spec.shear_velocity / H * dmean * std::sqrt(rho / std::max(n / full_area, 1.0));
        ++inertial_n;
      }
      next += spec.record_every;
    }
    if (disp >= spec.shear_distance) break;
  }
  res.normal_stress_mean = inertial_n ? sum_n / double(inertial_n) : 0.0;
  res.inertial_number = inertial_n ? inertial_sum / double(inertial_n) : 0.0;
}

// Peak and residual from the curve. The peak's normal stress is the mean over
// the same window as its shear stress, both on the overlap area, so that the
// envelope's points are stresses on one plane.
void take_peak_and_residual(const DirectShearSpec& spec, DirectShearResult& res) {
  std::vector<double> xs, taus, sigmas;
  for (const auto& p : res.curve)
    xs.push_back(p.displacement), taus.push_back(p.shear_stress), sigmas.push_back(p.normal_stress);
  const WindowPeak peak = peak_of_window_means(xs, taus, spec.peak_window);
  res.peak_shear_stress = peak.value;
  res.displacement_at_peak = peak.centre;
  res.normal_stress_at_peak = mean_over(sigmas, peak);
  double rsum = 0;
  int rn = 0;
  for (const auto& p : res.curve)
    if (p.displacement >= 0.8 * spec.shear_distance) rsum += p.shear_stress, ++rn;
  res.residual_shear_stress = rn ? rsum / rn : 0.0;
}

}  // namespace

DirectShearResult run_direct_shear(World w, double D, double H, const DirectShearSpec& spec) {
  const auto t_start = std::chrono::steady_clock::now();
  const double R = 0.5 * D;
  if (w.walls.size() < 2 || w.walls[ShearBoxWall::lower_box].shape != WallShape::cylinder)
    throw Error("direct shear: the specimen has no mould to split into the box halves");
  build_shear_box(w, R, 0.5 * H);
  // The servo holds the normal force of the pressure on the full section, as
  // a lab's dead weight does; the stresses on the shrinking overlap follow.
  Servo servo;
  servo.wall = ShearBoxWall::platen;
  servo.target_force = spec.normal_pressure * M_PI * R * R;
  servo.gain = spec.servo_gain;
  servo.integral_gain = 0.0;
  servo.max_speed = spec.servo_max_speed;
  w.servos = {servo};
  DirectShearResult res;
  res.particles = w.p.size();
  res.bonds_before_consolidation = w.bond_count();
  consolidate(w, spec, res);
  res.bonds_at_shear_start = w.bond_count();
  const auto t_shear = std::chrono::steady_clock::now();
  shear(w, R, H, spec, res);
  res.bonds_at_end = w.bond_count();
  take_peak_and_residual(spec, res);
  const auto t_end = std::chrono::steady_clock::now();
  res.wall_seconds = std::chrono::duration<double>(t_end - t_start).count();
  res.shear_wall_seconds = std::chrono::duration<double>(t_end - t_shear).count();
  return res;
}

}  // namespace terron
