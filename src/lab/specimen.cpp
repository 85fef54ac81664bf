#include "lab/specimen.hpp"

#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "io/scenario.hpp"
#include "run/progress_meter.hpp"
#include "run/runner.hpp"
#include "run/setup.hpp"

namespace terron {

double settle(World& w, double ratio, double max_time, double min_time,
              const char* progress_label) {
  const double t0 = w.time;
  const std::int64_t steps0 = w.step_count;
  ProgressMeter meter;
  if (progress_label) meter = ProgressMeter(std::string(progress_label) + ": settling");
  while (w.time - t0 < max_time) {
    w.run_steps(100);
    if (w.time - t0 >= min_time && kinetic_ratio(w) < ratio) break;
    // The fraction is of the longest the deposition may take: it stops
    // earlier once the grains are at rest.
    meter.update((w.time - t0) / max_time, w.step_count - steps0, [&] {
      char text[128];
      std::snprintf(text, sizeof text,
                    " of at most %.2f s simulated, kinetic ratio %.1e (at rest below %.0e)",
                    max_time, kinetic_ratio(w), ratio);
      return std::string(text);
    });
  }
  return w.time - t0;
}

void measure_specimen(const World& w, double diameter, SpecimenReport& rep) {
  rep.particles = w.p.size();
  rep.bonds = w.bond_count();
  double top = 0, solid = 0;
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    top = std::max(top, w.p.x[i].z() + w.p.r[i]);
    solid += 4.0 / 3.0 * M_PI * std::pow(w.p.r[i], 3);
  }
  rep.height = top;
  const double vol = M_PI * 0.25 * diameter * diameter * top;
  rep.porosity = vol > 0 ? 1.0 - solid / vol : 0.0;
  const auto c = w.coordination();
  double sum = 0;
  for (auto k : c) sum += k;
  rep.coordination = c.empty() ? 0.0 : sum / double(c.size());
}

World make_specimen(const SpecimenSpec& s, SpecimenReport& rep) {
  if (!(s.radius_max >= s.radius_min && s.radius_min > 0))
    throw Error("specimen: radius_min must be > 0 and <= radius_max");
  World w;
  w.materials = {s.soil, s.wall};
  w.materials[0].friction_angle_deg = deposition_friction_deg(s);
  w.model = s.model;
  w.rng.reseed(s.seed);
  const double R = 0.5 * s.diameter;
  // A loose lattice of spacing 2 r_max settles to about half its height.
  double fill = 2.6 * s.height;
  GeneratorSpec g;
  g.region.type = "cylinder";
  g.region.centre = Vec3::Zero();
  g.region.radius = R;
  g.region.height = fill;
  g.radius_min = s.radius_min;
  g.radius_max = s.radius_max;
  g.material = 0;
  const double a = s.radius_min, b = s.radius_max;
  const double mean_r3 = b > a ? (std::pow(b, 4) - std::pow(a, 4)) / (4 * (b - a)) : a * a * a;
  const double vmean = 4.0 / 3.0 * M_PI * mean_r3;
  // Enough seeds to fill the target height at a solid fraction of 0.62, with margin.
  g.count = s.seeds > 0 ? s.seeds
                        : std::int64_t(std::ceil(0.62 * M_PI * R * R * s.height / vmean * 1.12));
  // A narrow mould holds fewer lattice sites per layer (wall effect): grow the
  // seeding column until the seeds fit.
  fill = generate_hcp_raising_top(
      g, w, fill, [](GeneratorSpec& gs, double top) { gs.region.height = top; },
      "specimen: cannot seed " + std::to_string(g.count) +
          " particles in the mould; give fewer seeds");
  rep.seeds = w.p.size();
  Wall base;
  base.name = "base";
  base.material = 1;
  Wall mould;
  mould.name = "mould";
  mould.shape = WallShape::cylinder;
  mould.radius = R;
  mould.length = fill + 0.01;
  mould.material = 1;
  w.walls = {base, mould};
  w.nl.skin = std::max(0.4 * s.radius_min,
                       1.05 * (s.model.bond_distance_factor - 1.0) * 2.0 * s.radius_max);
  w.prepare();
  w.dt = s.time_step_fraction * w.critical_time_step();
  w.local_damping = s.local_damping;
  // Seeds start at rest: the bed is not "at rest" before it has fallen.
  const double fall_time = std::sqrt(2.0 * fill / std::max(w.gravity.norm(), 1e-9));
  const char* label = s.progress ? "specimen" : nullptr;
  rep.settle_time = settle(w, s.settle_kinetic_ratio, s.settle_max_time, fall_time, label);
  if (s.precompression > 0) {
    // A platen pressed on with the servo, then lifted off.
    double top = 0;
    for (std::size_t i = 0; i < w.p.size(); ++i) top = std::max(top, w.p.x[i].z() + w.p.r[i]);
    Wall platen;
    platen.name = "precompression";
    platen.origin = Vec3(0, 0, top + 0.2 * s.radius_min);
    platen.normal = -Vec3::UnitZ();
    platen.material = 1;
    w.walls.push_back(platen);
    w.rebuild_neighbours();
    Servo sv;
    sv.wall = Index(w.walls.size() - 1);
    sv.target_force = s.precompression * M_PI * R * R;
    sv.max_speed = 0.05;
    w.servos = {sv};
    settle(w, s.settle_kinetic_ratio, s.settle_max_time, 0.0, label);
    w.servos.clear();
    w.walls.back().velocity = Vec3(0, 0, 0.05);
    w.run_steps(std::int64_t(std::ceil(2 * s.radius_max / 0.05 / w.dt)));
    w.walls.pop_back();
    w.rebuild_neighbours();
    settle(w, s.settle_kinetic_ratio, s.settle_max_time, 0.0, label);
  }
  std::vector<char> remove(w.p.size(), 0);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    remove[i] = w.p.x[i].z() > s.height;
    kept += !remove[i];
  }
  if (kept == w.p.size())
    throw Error("specimen: the settled bed is lower than the target height " +
                std::to_string(s.height) + " m; give more seeds");
  w.remove_particles(remove);
  w.walls[1].length = s.height + 2 * s.radius_max;
  w.rebuild_neighbours();
  // Let the trimmed surface come to rest before bonding.
  settle(w, s.settle_kinetic_ratio, 0.1 * s.settle_max_time);
  if (s.form_bonds && s.model.cohesion == CohesionModel::bond) w.form_bonds();
  if (w.materials[0].friction_angle_deg != s.soil.friction_angle_deg) {
    w.materials[0] = s.soil;
    w.prepare();  // the pair constants follow the material; contacts and bonds are kept
  }
  for (auto& v : w.p.v) v.setZero();
  for (auto& om : w.p.w) om.setZero();
  measure_specimen(w, s.diameter, rep);
  return w;
}

}  // namespace terron
