#include "world/setup.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "contact/registry.hpp"
#include "core/error.hpp"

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
    if (reg.type == "box")
      return (x - lo).minCoeff() >= R && (hi - x).minCoeff() >= R;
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
        const Vec3 x = lo + Vec3((2 * i + ((j + k) % 2)) * R, dy * (j + (k % 2) / 3.0),
                                 R + k * dz);
        if (!inside(x)) continue;
        const double r = w.rng.uniform(g.radius_min, g.radius_max);
        w.p.add(first_id + std::uint32_t(made), x, r, w.materials[g.material].density,
                g.material);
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
  w.prepare();
  const double crit = w.critical_time_step();
  if (!std::isnan(s.dt)) {
    if (s.dt > crit) {
      std::ostringstream os;
      os << s.path << ": [simulation] time_step = " << s.dt
         << " s is above the stability limit " << crit
         << " s (stiffest contact, lightest particle); allowed: time_step < " << crit
         << " s, or leave it out to use safety_factor x " << crit << " s";
      throw Error(os.str());
    }
    w.dt = s.dt;
  } else {
    w.dt = std::isfinite(crit) ? s.safety_factor * crit : 1e-6;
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
  auto kn_pair = [&](double a, double b) {
    if (s.model.normal == NormalModel::constant) return pc.k_coef;
    const double r = std::min(a, b);
    return pc.k_coef * M_PI * r * r / (a + b);
  };
  d.kn_min_pair = kn_pair(rmin, rmin);
  d.kn_max_pair = kn_pair(rmax, rmax);
  for (const auto& wall : w.walls) {
    const PairConstants& pw = w.wall_constants(0, wall.material);
    d.kn_max_wall = std::max(d.kn_max_wall, s.model.normal == NormalModel::constant
                                                ? pw.k_coef
                                                : pw.k_coef * M_PI * rmax);
  }
  d.ks_ratio = pc.ks_ratio;
  const double m = w.materials[0].density * 4.0 / 3.0 * M_PI * rmin * rmin * rmin;
  if (s.model.damping == DampingModel::viscous) {
    d.eta_n = 2 * pc.beta_n * std::sqrt(d.kn_min_pair * m / 2);
    d.eta_s = 2 * pc.beta_s * std::sqrt(d.ks_ratio * d.kn_min_pair * m / 2);
  }
  // Per particle ~12 arrays (~220 B), per listed pair ~45 B, ~7 pairs each.
  d.memory_bytes = double(w.p.size()) * (220 + 7 * 45);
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
  os << "  eta_n, eta_s         " << d.eta_n << ", " << d.eta_s
     << " kg/s (smallest equal pair)\n";
  os << "  critical time step   " << d.critical_dt << " s\n";
  os << "  time step            " << d.dt << " s (" << d.dt / d.critical_dt
     << " of critical)\n";
  os << "  neighbour skin       " << w.nl.skin << " m\n";
  os << "  walls                " << w.walls.size() << "\n";
  os << "  stages               " << s.stages.size() << ", " << s.total_duration() << " s, about "
     << std::llround(s.total_duration() / d.dt) << " steps\n";
  os << "  memory estimate      " << d.memory_bytes / 1e6 << " MB\n";
  return os.str();
}

}  // namespace terron
