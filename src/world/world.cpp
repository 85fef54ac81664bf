#include "world/world.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "contact/interface.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/parallel.hpp"
#include "core/thread_governor.hpp"

namespace terron {

void World::prepare() {
  const std::size_t nm = materials.size();
  pp_table_.assign(nm * nm, {});
  pw_table_.assign(nm * nm, {});
  softening_bonds_ = false;
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < nm; ++b) {
      pp_table_[a * nm + b] =
          particle_pair_constants(materials[a], materials[b], model.normal, model.hentz);
      if (model.cohesion == CohesionModel::bond && pp_table_[a * nm + b].softening > 1.0)
        softening_bonds_ = true;
      pw_table_[a * nm + b] =
          particle_wall_constants(materials[a], materials[b], model.normal, model.hentz);
    }
  rebuild_neighbours();
}

double World::pair_kn(std::size_t i, std::size_t j) const {
  return pair_normal_stiffness(pair_constants(p.material[i], p.material[j]), model.normal, p.r[i],
                               p.r[j]);
}

double World::wall_kn(std::size_t i, const Wall& w) const {
  return surface_normal_stiffness(wall_constants(p.material[i], w.material), model.normal, p.r[i]);
}

double World::critical_time_step() const {
  if (p.size() == 0) return INFINITY;
  // k_n grows like r and m like r^3, so the smallest radius bounds k/m from
  // above; only materials that particles and active walls use count.
  const double rmin = p.min_radius();
  const std::size_t nm = materials.size();
  std::vector<char> on_particle(nm, 0), on_wall(nm, 0);
  for (auto m : p.material) on_particle[m] = 1;
  for (const auto& w : walls)
    if (w.active) on_wall[w.material] = 1;
  for (const auto& t : tools) on_wall[t.material] = 1;  // tools use the wall law
  double worst = 0.0, beta = 0.0;
  const double vol = 4.0 / 3.0 * M_PI * rmin * rmin * rmin;
  for (std::size_t a = 0; a < nm; ++a) {
    if (!on_particle[a]) continue;
    const double m = materials[a].density * vol;
    for (std::size_t b = 0; b < nm; ++b) {
      if (on_particle[b]) {
        const PairConstants& pp = pp_table_[a * nm + b];
        const double mb = materials[b].density * vol;
        const double kp = pair_normal_stiffness(pp, model.normal, rmin, rmin);
        worst = std::max(worst, kp * (m + mb) / (m * mb));
        if (model.damping == DampingModel::viscous) beta = std::max(beta, pp.beta_n);
      }
      if (on_wall[b]) {
        const PairConstants& pw = pw_table_[a * nm + b];
        const double kw = surface_normal_stiffness(pw, model.normal, rmin);
        worst = std::max(worst, kw / m);
        if (model.damping == DampingModel::viscous) beta = std::max(beta, pw.beta_n);
      }
    }
  }
  if (worst <= 0) return INFINITY;
  return 2.0 / std::sqrt(worst) * (std::sqrt(1.0 + beta * beta) - beta);
}

void World::rebuild_neighbours() {
  std::vector<Index> identity(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) identity[i] = Index(i);
  if (nl.x_ref.size() != p.size()) identity.clear();  // fresh list: nothing to carry
  build_neighbours(identity.empty() ? std::vector<Index>{} : identity);
}

void World::build_neighbours(const std::vector<Index>& prev_of_new_in) {
  pair_records_fresh_ = false;  // the particles may be wrapped and reordered
  std::vector<Index> prev_of_new = prev_of_new_in;
  nl.periodic = periodic;
  if (periodic.on())
    for (auto& x : p.x) periodic.wrap(x);
  if (reorder_on_build && p.size() > 1) {
    const std::vector<Index> order = nl.spatial_order(p);
    p.permute(order);
    if (prev_of_new.empty()) {
      prev_of_new = order;
      if (nl.x_ref.size() != order.size()) prev_of_new.clear();
    } else {
      std::vector<Index> composed(order.size());
      for (std::size_t k = 0; k < order.size(); ++k) composed[k] = prev_of_new[order[k]];
      prev_of_new.swap(composed);
    }
  }
  const std::size_t old_n = nl.x_ref.size();
  nl.build(p, prev_of_new);
  std::vector<Index> new_of_prev(old_n, -1);
  for (std::size_t k = 0; k < prev_of_new.size(); ++k)
    if (prev_of_new[k] >= 0 && std::size_t(prev_of_new[k]) < old_n)
      new_of_prev[prev_of_new[k]] = Index(k);
  if (prev_of_new.empty())
    for (std::size_t k = 0; k < std::min(old_n, p.size()); ++k) new_of_prev[k] = Index(k);
  build_wall_candidates(new_of_prev);
  min_radius_ = p.min_radius();
  build_tool_candidates(new_of_prev);
  last_build_step_ = step_count;
}

void World::build_wall_candidates(const std::vector<Index>& new_of_prev) {
  const double skin = nl.skin;
  std::vector<Index> slot(p.size(), -1);
  for (auto& w : walls) {
    // Where each particle's old history sits in the old candidate list.
    std::fill(slot.begin(), slot.end(), -1);
    for (std::size_t q = 0; q < w.cand.size(); ++q) {
      const Index old = w.cand[q];
      if (std::size_t(old) < new_of_prev.size() && new_of_prev[old] >= 0)
        slot[new_of_prev[old]] = Index(q);
    }
    std::vector<Index> cand;
    std::vector<Vec3> shear;
    std::vector<std::uint8_t> flags;
    if (w.active) {
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double s = w.distance(p.x[i]);
        if (s < p.r[i] + skin && s > -p.r[i]) {
          cand.push_back(Index(i));
          const Index q = slot[i];
          shear.push_back(q >= 0 ? w.shear[q] : Vec3::Zero());
          flags.push_back(q >= 0 ? w.flags[q] : 0);
        }
      }
    }
    w.cand.swap(cand);
    w.shear.swap(shear);
    w.flags.swap(flags);
    w.displacement_since_build.setZero();
  }
}

double World::wall_max_displacement() const {
  double m = 0.0;
  for (const auto& w : walls)
    if (w.active) m = std::max(m, w.displacement_since_build.norm());
  return m;
}

void World::move_walls_and_servos() {
  for (Servo& s : servos) {
    Wall& w = walls[s.wall];
    // Compressive force the particles exert along the wall's normal.
    const double f = -w.force.dot(w.normal);
    const double e = s.target_force - f;
    double v = s.max_speed;  // no contact yet: approach, and keep the integral at rest
    if (w.contact_stiffness > 0.0) {
      // Rises over ~20 steps (a loading specimen stiffens: lagging behind
      // it raised the true gain and the servo oscillated at 90 kPa) and
      // decays over ~500 (grains that lose the platen for a moment do not
      // lengthen the steps).
      const double k = w.contact_stiffness, ks = s.stiffness_smoothed;
      s.stiffness_smoothed = ks > 0.0 ? ks + (k - ks) / (k > ks ? 20.0 : 500.0) : k;
    }
    if (w.contact_stiffness > 0.0) {
      // The force this step's move adds: k dz from the springs and eta (v - v_last)
      // from the dashpots (they answer the change of speed at once). The move asks
      // for the PI share of the error and pays the dashpots' change with it. Asking
      // it of the springs alone (eta 6x k dt on a lab platen at beta_n 0.3) overshot
      // every step: a +-0.5 m/s oscillation that never settled (BENCHMARKS.md, "The
      // platen servo"). Without damping this is the springs-only servo, bit for bit.
      const double eta = s.stiffness_smoothed * (w.contact_damping / w.contact_stiffness);
      const double v_last = w.velocity.dot(w.normal);
      const double v_try = (s.gain * e + s.integral_gain * (s.error_sum + e) + eta * v_last) /
                           (s.stiffness_smoothed * dt + eta);
      // Anti-windup: the sum only grows while the wall is not at its speed limit.
      if (std::abs(v_try) < s.max_speed) s.error_sum += e;
      v = v_try;
    }
    v = std::clamp(v, -s.max_speed, s.max_speed);
    const Vec3 tangential = s.fixed_velocity - s.fixed_velocity.dot(w.normal) * w.normal;
    w.velocity = tangential + v * w.normal;
  }
  for (auto& w : walls) {
    if (!w.active) continue;
    const Vec3 d = w.velocity * dt;
    w.origin += d;
    w.displacement_since_build += d;
  }
}

double World::first_half_kick_drift() {
  // One pass: kick and drift, clear the force accumulators for this step, and
  // measure the displacement since the last neighbour build.
  const std::int64_t n = std::int64_t(p.size());
  const double h = 0.5 * dt;
  const bool have_ref = nl.x_ref.size() == p.size();
  const PeriodicAxis per = periodic;
  const bool is_periodic = per.on();
  // The pair law's records while the values are at hand (world/pair_kernels.hpp).
  const bool records = use_pair_records();
  if (records) pair_records_.resize(p.size());
  const double m2 = parallel_max(n, [&](std::int64_t i, double& m2) {
    if (p.mobility[i] != Mobility::fixed) {
      p.v[i] += h * p.inv_m[i] * p.f[i];
      p.w[i] += h * p.inv_I[i] * p.t[i];
      p.x[i] += dt * p.v[i];
      if (is_periodic) per.wrap(p.x[i]);
    }
    if (records) write_pair_record(p, std::size_t(i), pair_records_[i]);
    p.f[i].setZero();
    p.t[i].setZero();
    if (have_ref) {
      Vec3 d = p.x[i] - nl.x_ref[i];
      if (is_periodic) per.fold(d);
      m2 = std::max(m2, d.squaredNorm());
    }
  });
  pair_records_fresh_ = records;
  return have_ref ? std::sqrt(m2) : INFINITY;
}

void World::second_half_kick() {
  const std::int64_t n = std::int64_t(p.size());
  const double h = 0.5 * dt;
  const double alpha = local_damping;
  const double vmax2 = parallel_max(n, [&](std::int64_t i, double& vmax2) {
    if (p.mobility[i] == Mobility::fixed) return;
    Vec3 f = p.f[i] + p.m[i] * gravity;
    Vec3 t = p.t[i];
    if (alpha > 0.0) {
      // Cundall's local damping opposes the velocity at the half step with a
      // fraction of the out-of-balance force, component by component.
      for (int c = 0; c < 3; ++c) {
        const double sv = double(p.v[i][c] > 0) - double(p.v[i][c] < 0);
        const double sw = double(p.w[i][c] > 0) - double(p.w[i][c] < 0);
        f[c] -= alpha * std::abs(f[c]) * sv;
        t[c] -= alpha * std::abs(t[c]) * sw;
      }
    }
    p.f[i] = f;
    p.t[i] = t;
    p.v[i] += h * p.inv_m[i] * f;
    p.w[i] += h * p.inv_I[i] * t;
    const double v2 = p.v[i].squaredNorm();
    // NaN propagates through max as "not less than": keep it visible.
    if (!(v2 <= vmax2)) vmax2 = std::isnan(v2) ? INFINITY : v2;
  });
  // A particle that moves more than a quarter of the smallest radius per step
  // can no longer be resolved by the contact law.
  const double limit = 0.25 * min_radius_ / dt;
  if (!(vmax2 <= limit * limit)) check_stability();
}

void World::check_stability() const {
  const double limit = 0.25 * p.min_radius() / dt;  // recomputed: only on the failure path
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool bad_x = !p.x[i].allFinite(), bad_v = !p.v[i].allFinite() || !p.w[i].allFinite();
    const double speed = p.v[i].norm();
    if (bad_x || bad_v || speed > limit) {
      std::ostringstream os;
      os << "unstable at step " << step_count << " (t = " << time << " s): particle " << p.id[i]
         << " at (" << p.x[i].transpose() << ") has ";
      if (bad_x || bad_v)
        os << "a non-finite position or velocity";
      else
        os << "speed " << speed << " m/s, more than a quarter of the smallest radius per step ("
           << limit << " m/s at dt = " << dt << " s)";
      os << ". Reduce the time step (safety_factor: in [simulation] of a scenario, [bin] of a "
            "tillage file, the specimen's table of a lab or calibration file) or the loading "
            "speed.";
      throw InstabilityError(os.str());
    }
  }
}

void World::step() {
  thread_governor_tick();  // the thread count may follow the machine's load between steps
  timer.start();
  move_walls_and_servos();
  move_tools();
  timer.stop(Phase::motion);
  const double dp = first_half_kick_drift();
  timer.stop(Phase::integrate);
  const double surface_dp = std::max(wall_max_displacement(), tool_max_displacement());
  if (dp > 0.5 * nl.skin || dp + surface_dp > nl.skin) {
    std::vector<Index> identity(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) identity[i] = Index(i);
    build_neighbours(identity);
  }
  timer.stop(Phase::neighbours);
  compute_pair_forces();
  compute_wall_forces();
  compute_tool_forces();
  second_half_kick();
  pair_records_fresh_ = false;
  timer.stop(Phase::integrate);
  ++step_count;
  time += dt;
}

std::size_t World::form_bonds() {
  std::size_t n = 0;
  if (model.cohesion != CohesionModel::bond) return 0;
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const Index i = nl.pi[k], j = nl.pj[k];
    const double s = p.r[i] + p.r[j];
    const double d = branch(i, j).norm();
    if (d < model.bond_distance_factor * s &&
        pair_constants(p.material[i], p.material[j]).tensile > 0.0) {
      if (!(nl.history.flags[k] & kBonded)) ++n;
      nl.history.flags[k] |= kBonded;
      nl.history.delta0[k] = model.bond_starts_unloaded ? s - d : 0.0;
      nl.history.bond_damage[k] = 0.0;
    }
  }
  return n;
}

void World::remove_particles(const std::vector<char>& remove) {
  std::vector<Index> prev_of_new;
  std::vector<char> keep(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    keep[i] = !remove[i];
    if (keep[i]) prev_of_new.push_back(Index(i));
  }
  p.compact(keep);
  build_neighbours(prev_of_new);
}

EnergyBreakdown World::energy() const {
  EnergyBreakdown e;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.mobility[i] == Mobility::fixed) continue;
    e.kinetic_translation += 0.5 * p.m[i] * p.v[i].squaredNorm();
    e.kinetic_rotation += 0.5 * 0.4 * p.m[i] * p.r[i] * p.r[i] * p.w[i].squaredNorm();
    e.gravity_potential -= p.m[i] * gravity.dot(p.x[i]);
  }
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const Index i = nl.pi[k], j = nl.pj[k];
    const std::uint8_t fl = nl.history.flags[k];
    const double delta = p.r[i] + p.r[j] - branch(i, j).norm();
    const bool bonded = fl & kBonded;
    if (delta <= 0 && !bonded) continue;
    const double kn = pair_kn(i, j);
    const double u = delta - (bonded ? nl.history.delta0[k] : 0.0);
    e.elastic_normal += 0.5 * kn * u * u;
    const double ks = pair_constants(p.material[i], p.material[j]).ks_ratio * kn;
    if (ks > 0) e.elastic_tangential += 0.5 * nl.history.shear[k].squaredNorm() / ks;
  }
  for (const auto& w : walls) {
    if (!w.active) continue;
    for (std::size_t q = 0; q < w.cand.size(); ++q) {
      const Index i = w.cand[q];
      const WallGeometryHit h = w.hit(p.x[i], p.r[i]);
      if (h.delta <= 0) continue;
      const double kn = wall_kn(i, w);
      e.elastic_normal += 0.5 * kn * h.delta * h.delta;
      const double ks = wall_constants(p.material[i], w.material).ks_ratio * kn;
      if (ks > 0) e.elastic_tangential += 0.5 * w.shear[q].squaredNorm() / ks;
    }
  }
  for (const auto& t : tools) {
    e.elastic_normal += t.energy_normal;
    e.elastic_tangential += t.energy_tangential;
  }
  return e;
}

std::vector<std::int32_t> World::coordination() const {
  std::vector<std::int32_t> c(p.size(), 0);
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const Index i = nl.pi[k], j = nl.pj[k];
    const double s = p.r[i] + p.r[j];
    if (branch(i, j).squaredNorm() < s * s) ++c[i], ++c[j];
  }
  return c;
}

std::vector<std::int32_t> World::intact_bonds() const {
  std::vector<std::int32_t> c(p.size(), 0);
  for (std::size_t k = 0; k < nl.size(); ++k)
    if (nl.history.flags[k] & kBonded) ++c[nl.pi[k]], ++c[nl.pj[k]];
  return c;
}

std::size_t World::bond_count() const {
  std::size_t n = 0;
  for (auto f : nl.history.flags) n += (f & kBonded) ? 1 : 0;
  return n;
}

std::uint64_t World::state_hash() const {
  Fnv1a h;
  h.vec(p.id);
  h.vec(p.x);
  h.vec(p.v);
  h.vec(p.w);
  h.vec(p.r);
  h.vec(nl.pi);
  h.vec(nl.pj);
  h.vec(nl.history.shear);
  h.vec(nl.history.flags);
  for (const auto& w : walls) {
    h.bytes(w.origin.data(), sizeof(double) * 3);
    h.bytes(w.velocity.data(), sizeof(double) * 3);
    h.vec(w.shear);
  }
  for (const auto& t : tools) {
    h.bytes(t.orientation.coeffs().data(), sizeof(double) * 4);
    h.bytes(t.reference.data(), sizeof(double) * 3);
    h.vec(t.cand);
    h.vec(t.hist_key);
    h.vec(t.hist_shear);
  }
  h.bytes(&step_count, sizeof step_count);
  h.bytes(&time, sizeof time);
  return h.h;
}

}  // namespace terron
