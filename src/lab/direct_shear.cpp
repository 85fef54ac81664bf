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

double peak_of_moving_mean(const std::vector<double>& x, const std::vector<double>& y,
                           double window, double* at) {
  if (x.size() != y.size() || x.empty()) throw Error("peak of a curve: no points");
  const double tol = 1e-9 * std::max(window, std::abs(x.back()));
  if (x.back() - x.front() + tol < window)
    throw Error("peak of a curve: the window (" + std::to_string(window) +
                " m) is longer than the curve (" + std::to_string(x.back() - x.front()) + " m)");
  double best = -std::numeric_limits<double>::infinity(), where = x.front();
  for (std::size_t i = 0; i < x.size() && x[i] + window <= x.back() + tol; ++i) {
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t j = i; j < x.size() && x[j] <= x[i] + window + tol; ++j) sum += y[j], ++n;
    if (sum / double(n) > best) best = sum / double(n), where = x[i] + 0.5 * window;
  }
  if (at) *at = where;
  return best;
}

DirectShearResult run_direct_shear(World w, double D, double H, const DirectShearSpec& spec) {
  const auto t_start = std::chrono::steady_clock::now();
  const double R = 0.5 * D, half = 0.5 * H;
  if (w.walls.size() < 2 || w.walls[1].shape != WallShape::cylinder)
    throw Error("direct shear: the specimen has no mould to split into the box halves");
  const std::uint16_t steel = w.walls[1].material;
  double top = 0, rmax = w.p.max_radius();
  for (std::size_t i = 0; i < w.p.size(); ++i) top = std::max(top, w.p.x[i].z() + w.p.r[i]);

  // Walls: 0 base, 1 lower half, 2 upper half, 3 lower flange, 4 upper flange, 5 platen.
  Wall& lower = w.walls[1];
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
  w.walls.resize(2);
  w.walls.push_back(upper);
  w.walls.push_back(lower_flange);
  w.walls.push_back(upper_flange);
  w.walls.push_back(platen);
  w.prepare();
  w.local_damping = 0.0;

  const double full_area = M_PI * R * R;
  Servo servo;
  servo.wall = 5;
  servo.target_force = spec.normal_pressure * full_area;
  servo.gain = spec.servo_gain;
  servo.integral_gain = 0.0;
  servo.max_speed = spec.servo_max_speed;
  w.servos = {servo};
  // Consolidate: proportional servo until the platen force, averaged over 200
  // steps, is within 5 % of the target (the approach would wind the integral
  // up), then PI until three such averages in a row are within 1 % and the
  // grains are at rest.
  const double t0 = w.time;
  const std::int64_t steps_at_start = w.step_count;
  int settled_windows = 0;
  // Consolidation ends when the pressure settles, which cannot be foreseen:
  // the fraction is of the longest it may take, with the pressure error beside it.
  ProgressMeter consolidation_meter;
  if (spec.progress)
    consolidation_meter =
        ProgressMeter("consolidation at " +
                      std::to_string(int(std::lround(spec.normal_pressure / 1e3))) + " kPa");
  double err = 1.0;
  while (w.time - t0 < spec.consolidation_max_time && settled_windows < 3) {
    consolidation_meter.update(
        (w.time - t0) / spec.consolidation_max_time, w.step_count - steps_at_start, [&] {
          char b[64];
          std::snprintf(b, sizeof b, " of the longest, pressure off %.1f %%", 100 * err);
          return std::string(b);
        });
    double sum = 0;
    for (int k = 0; k < 200; ++k) {
      w.step();
      sum += w.walls[5].force.z();
    }
    err = std::abs(sum / 200 - servo.target_force) / servo.target_force;
    if (err < 0.05) w.servos[0].integral_gain = spec.servo_integral_gain;
    settled_windows = err < 0.01 && kinetic_ratio(w) < 1e-4 ? settled_windows + 1 : 0;
  }

  DirectShearResult res;
  res.particles = w.p.size();
  res.consolidation_seconds = w.time - t0;
  res.consolidation_steps = w.step_count - steps_at_start;
  const auto t_shear = std::chrono::steady_clock::now();
  const Vec3 v(spec.shear_velocity, 0, 0);
  w.walls[2].velocity = v;
  w.walls[4].velocity = v;
  w.servos[0].fixed_velocity = v;
  const double z0 = w.walls[5].origin.z();
  const double x0 = w.walls[2].origin.x();
  double next = 0.0, sum_n = 0;
  double dmean = 0;
  double rho = w.materials[0].density;
  for (double r : w.p.r) dmean += 2 * r;
  dmean /= double(std::max<std::size_t>(1, w.p.size()));
  double inertial_sum = 0;
  std::size_t inertial_n = 0;
  // Forces are averaged over each recording interval: single steps see the
  // rattle of individual contacts, not the load the specimen carries.
  double f_shear_sum = 0, n_sum = 0;
  int n_steps = 0;
  ProgressMeter meter;
  if (spec.progress)
    meter = ProgressMeter("direct shear at " +
                          std::to_string(int(std::lround(spec.normal_pressure / 1e3))) + " kPa");
  std::int64_t shear_steps = 0;
  for (;;) {
    w.step();
    const double disp = w.walls[2].origin.x() - x0;
    meter.update(disp / spec.shear_distance, ++shear_steps);
    f_shear_sum += w.walls[0].force.x() + w.walls[1].force.x() + w.walls[3].force.x();
    n_sum += w.walls[5].force.z();
    ++n_steps;
    if (disp + 1e-15 >= next || disp >= spec.shear_distance) {
      const double n = n_sum / n_steps;
      const double dev = std::abs(n - servo.target_force) / servo.target_force;
      if (disp > 0.05 * spec.shear_distance)  // after the servo caught up with the start of shear
        res.normal_pressure_max_deviation = std::max(res.normal_pressure_max_deviation, dev);
      ShearPoint p;
      p.displacement = disp;
      p.shear_force = f_shear_sum / n_steps;
      f_shear_sum = n_sum = 0;
      n_steps = 0;
      p.area = circle_overlap_area(R, disp);
      p.shear_stress = p.shear_force / p.area;
      p.normal_stress = n / p.area;
      p.platen_rise = w.walls[5].origin.z() - z0;
      res.curve.push_back(p);
      if (res.curve.size() > 1) sum_n += n / full_area;  // the first point is a single step
      const EnergyBreakdown e = w.energy();
      const double elastic = e.elastic_normal + e.elastic_tangential;
      if (elastic > 0)
        res.kinetic_to_elastic_max = std::max(
            res.kinetic_to_elastic_max, (e.kinetic_translation + e.kinetic_rotation) / elastic);
      if (res.curve.size() > 1) {  // the first point is a single step's force
        const double p_mean = std::max(n / full_area, 1.0);
        inertial_sum += spec.shear_velocity / H * dmean * std::sqrt(rho / p_mean);
        ++inertial_n;
      }
      next += spec.record_every;
    }
    if (disp >= spec.shear_distance) break;
  }
  std::vector<double> xs, taus;
  for (const auto& p : res.curve) xs.push_back(p.displacement), taus.push_back(p.shear_stress);
  res.peak_shear_stress =
      peak_of_moving_mean(xs, taus, spec.peak_window, &res.displacement_at_peak);
  double rsum = 0;
  int rn = 0;
  for (const auto& p : res.curve)
    if (p.displacement >= 0.8 * spec.shear_distance) rsum += p.shear_stress, ++rn;
  res.residual_shear_stress = rn ? rsum / rn : 0.0;
  res.normal_stress_mean = res.curve.size() > 1 ? sum_n / double(res.curve.size() - 1) : 0.0;
  res.inertial_number = inertial_n ? inertial_sum / double(inertial_n) : 0.0;
  const auto t_end = std::chrono::steady_clock::now();
  res.wall_seconds = std::chrono::duration<double>(t_end - t_start).count();
  res.shear_wall_seconds = std::chrono::duration<double>(t_end - t_shear).count();
  res.shear_steps = shear_steps;
  return res;
}

}  // namespace terron
