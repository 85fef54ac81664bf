#include "lab/compression.hpp"

#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "run/progress_meter.hpp"

namespace terron {

// Least squares over the rise that first reaches 50 % of the peak, from 10 %
// of it up to and including the first point above 50 %. Points after that are
// left out: a specimen that yields into a noisy plateau has its maximum late,
// and the plateau before it gave a negative slope (measured on the paper's
// 100 mm specimen at c_mu 80 kPa: -8.3 kPa). A point below 10 % starts the fit
// again: the intact specimen rebounding off the platen (a peak of 3 kPa and
// back to zero before a 29 kPa failure, PeakTracker) is not the rise.
double initial_modulus(const std::vector<CompressionPoint>& curve, double ucs,
                       double strain_at_peak) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const auto& p : curve) {
    if (p.strain > strain_at_peak) break;
    if (p.stress < 0.1 * ucs) {
      sx = sy = sxx = sxy = 0, n = 0;
      continue;
    }
    sx += p.strain, sy += p.stress, sxx += p.strain * p.strain, sxy += p.strain * p.stress, ++n;
    if (p.stress > 0.5 * ucs) break;
  }
  return n >= 2 && n * sxx - sx * sx > 0 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : 0.0;
}

bool past_the_peak(const std::vector<CompressionPoint>& curve, double ucs, double strain_at_peak,
                   double fraction, double window) {
  if (!(ucs > 0) || curve.size() < 2) return false;
  const double last = curve.back().strain;
  if (last <= 2 * strain_at_peak || last - strain_at_peak < window) return false;
  std::size_t n = 0;
  for (auto it = curve.rbegin(); it != curve.rend() && last - it->strain <= window; ++it, ++n)
    if (it->stress >= fraction * ucs) return false;
  return n >= 2;
}

void PeakTracker::add(double strain, double stress, std::size_t bonds_intact) {
  if (failed) return;
  if (stress > largest) {
    largest = stress, strain_at_largest = strain;
    lowest_after = std::numeric_limits<double>::infinity();
  } else {
    lowest_after = std::min(lowest_after, stress);
  }
  const bool broken =
      bonds_at_start == 0 || double(bonds_at_start - std::min(bonds_at_start, bonds_intact)) >=
                                 broken_bonds_min * double(bonds_at_start);
  failed = largest > floor && lowest_after <= (1 - drop) * largest && broken;
}

double failure_floor(const World& w, double area) {
  double weight = 0;
  for (std::size_t i = 0; i < w.p.size(); ++i) weight += w.p.m[i] * 9.81;
  double floor = 2 * weight / area;
  // Bonded: the platen seats on the top grains first, with peaks of ~1.4 kPa
  // at 0.09 % strain that fall by more than 10 % (measured on the Table 1
  // specimen, for every bond strength alike); the first failures measured on
  // that specimen came at 0.10-0.20 of the weaker bond strength (9 sets of
  // c_mu and t). A tenth of that, 0.02 min(c_mu, t), parts the two.
  const Material& soil = w.materials.at(0);
  const double bond = std::min(soil.cohesion, soil.tensile_strength);
  if (w.model.cohesion == CohesionModel::bond && bond > 0) floor = std::max(floor, 0.02 * bond);
  return floor;
}

CompressionResult run_unconfined_compression(World w, double D, const CompressionSpec& spec) {
  const auto t_start = std::chrono::steady_clock::now();
  const double R = 0.5 * D, area = M_PI * R * R;
  for (auto& wall : w.walls)
    if (wall.shape == WallShape::cylinder) wall.active = false;  // the mould comes off
  double top = 0, rmax = w.p.max_radius();
  for (std::size_t i = 0; i < w.p.size(); ++i) top = std::max(top, w.p.x[i].z() + w.p.r[i]);
  Wall platen;
  platen.name = "platen";
  platen.origin = Vec3(0, 0, top + 0.02 * rmax);
  platen.normal = -Vec3::UnitZ();
  platen.material = w.walls.empty() ? 0 : w.walls[0].material;
  platen.velocity = Vec3(0, 0, -spec.platen_velocity);
  w.walls.push_back(platen);
  const std::size_t ip = w.walls.size() - 1;
  w.rebuild_neighbours();
  w.local_damping = 0.0;
  w.servos.clear();

  CompressionResult res;
  res.particles = w.p.size();
  res.height0 = top;
  double dmean = 0;
  for (double r : w.p.r) dmean += 2 * r;
  dmean /= double(std::max<std::size_t>(1, w.p.size()));
  const double rho = w.materials[0].density;
  const double z0 = w.walls[ip].origin.z();
  double next = 0;
  // The platen force is averaged over each recording interval: single steps
  // see the rattle of individual contacts, not the load the specimen carries.
  double force_sum = 0;
  int force_n = 0;
  ProgressMeter meter;
  if (spec.progress) meter = ProgressMeter("unconfined compression");
  std::int64_t steps = 0;
  PeakTracker peak;
  peak.drop = spec.peak_drop;
  peak.floor = failure_floor(w, area);
  peak.bonds_at_start = w.bond_count();
  peak.broken_bonds_min = spec.failure_broken_bonds;
  const double max_strain =
      std::max(spec.final_strain, spec.max_strain > 0 ? spec.max_strain : 2 * spec.final_strain);
  // A specimen whose stress stays below stop_below_fraction_of_peak of a peak
  // above the floor for stop_after_strain has failed, however few bonds broke:
  // it carries nothing (measured: a weak-tensile clay specimen at zero stress
  // over 0.5 % of strain with 0.7 % of its bonds broken, its top fallen off).
  bool stopped_past_the_peak = false;
  for (;;) {
    w.step();
    force_sum += w.walls[ip].force.z();
    ++force_n;
    const double strain = (z0 - w.walls[ip].origin.z()) / top;
    meter.update(strain / spec.final_strain, ++steps);
    const bool at_end = strain >= max_strain || (strain >= spec.final_strain && peak.passed());
    if (strain >= next || at_end) {
      const double stress = force_sum / force_n / area;
      force_sum = 0;
      force_n = 0;
      res.curve.push_back({strain, stress, w.bond_count()});
      peak.add(strain, stress, res.curve.back().bonds);
      res.ucs = peak.largest, res.strain_at_peak = peak.strain_at_largest;
      const EnergyBreakdown e = w.energy();
      const double el = e.elastic_normal + e.elastic_tangential;
      if (el > 0)
        res.kinetic_to_elastic_max =
            std::max(res.kinetic_to_elastic_max, (e.kinetic_translation + e.kinetic_rotation) / el);
      next += spec.record_every_strain;
      if (spec.stop_below_fraction_of_peak > 0 &&
          past_the_peak(res.curve, res.ucs, res.strain_at_peak, spec.stop_below_fraction_of_peak,
                        spec.stop_after_strain)) {
        stopped_past_the_peak = true;
        break;
      }
    }
    if (at_end) break;
  }
  res.peak_passed = peak.passed_or_fell_apart(stopped_past_the_peak);
  res.youngs_modulus = initial_modulus(res.curve, res.ucs, res.strain_at_peak);
  // Unconfined: the stress scale is the strength itself (early points carry
  // almost no stress, and p -> 0 would send I to infinity).
  res.inertial_number =
      spec.platen_velocity / top * dmean * std::sqrt(rho / std::max(res.ucs, 1.0));
  res.steps = steps;
  res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

}  // namespace terron
