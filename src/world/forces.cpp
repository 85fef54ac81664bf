// Contact force phases of World::step. The law is instantiated for the
// scenario's combination of sub-models and chosen once per step, never per
// contact. Forces are computed per pair in parallel and scattered onto
// particles in a fixed order (world/pair_scatter.cpp), so the result is
// bitwise the same for any thread count.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "contact/interface.hpp"
#include "contact/surface_dispatch.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "world/world.hpp"

namespace terron {

namespace {

struct PairKernelArgs {
  const ParticleStore& p;
  NeighbourList& nl;
  const std::vector<Index>& active;
  const std::vector<PairConstants>& table;
  std::size_t nmat;
  NormalModel normal;
  bool reform;
  bool unloaded;
  double dt;
  std::vector<Vec3>& F;
  std::vector<Vec3>& Ti;
  std::vector<Vec3>& Tj;
};

// Out of line on purpose: inlined, the periodic branch tipped GCC into
// calling Eigen's 3-vector assignments out of line in the whole kernel (19 %
// slower without any periodic axis, measured on a tillage pass).
__attribute__((noinline)) void fold_periodic(Vec3& d, const PeriodicAxis& per) { per.fold(d); }

// The pair law on every interacting pair. With contraction off (CMakeLists.txt)
// the law's bits do not depend on the loop's form, so one thread runs a plain loop
// (no OpenMP team, whose end costs a futex call per step).
template <DampingModel D, TangentialModel T, CohesionModel C, RollingModel R>
double pair_kernel(PairKernelArgs& a) {
  const auto& p = a.p;
  const std::int64_t n = std::int64_t(a.active.size());
  const PeriodicAxis per = a.nl.periodic;
  const bool periodic = per.on();
  // The largest overlap relative to the smaller radius.
  return parallel_max(n, [&](std::int64_t q, double& worst) {
    const Index k = a.active[q];
    const Index i = a.nl.pi[k], j = a.nl.pj[k];
    const PairConstants& pc = a.table[p.material[i] * a.nmat + p.material[j]];
    Vec3 dx = p.x[j] - p.x[i];
    if (periodic) [[unlikely]]
      fold_periodic(dx, per);
    const double d = dx.norm();
    const double ri = p.r[i], rj = p.r[j];
    ContactInput in;
    in.n = dx / d;
    in.delta = ri + rj - d;
    const double ai = ri - 0.5 * in.delta, aj = rj - 0.5 * in.delta;
    in.vc = p.v[i] - p.v[j] + (ai * p.w[i] + aj * p.w[j]).cross(in.n);
    in.spin_n = 0.5 * (p.w[i] + p.w[j]).dot(in.n);
    in.w_rel = p.w[i] - p.w[j];
    const double rmin = std::min(ri, rj);
    in.area = pair_interface_area(ri, rj);
    in.kn = pair_normal_stiffness(pc, a.normal, ri, rj);
    const double inv_sum = p.inv_m[i] + p.inv_m[j];
    in.m_eff = inv_sum > 0 ? 1.0 / inv_sum : 0.5 * (p.m[i] + p.m[j]);
    in.r_eff = ri * rj / (ri + rj);
    std::uint8_t& flags = a.nl.history.flags[k];
    if (C == CohesionModel::bond && a.reform && in.delta > 0 && !(flags & (kTouching | kBonded)) &&
        pc.tensile > 0) {
      flags |= kBonded;
      a.nl.history.delta0[k] = a.unloaded ? in.delta : 0.0;
    }
    ContactOutput out;
    if (evaluate_contact<D, T, C, R>(in, pc, a.dt, a.nl.history.shear[k], flags,
                                     a.nl.history.delta0[k], out)) {
      flags |= kTouching;
      a.F[q] = out.force;
      a.Ti[q] = ai * out.torque_i_per_arm + out.rolling_torque;
      a.Tj[q] = aj * out.torque_i_per_arm - out.rolling_torque;
      worst = std::max(worst, in.delta / rmin);
    } else {
      flags = 0;
      a.nl.history.shear[k].setZero();
      a.F[q].setZero();
      a.Ti[q].setZero();
      a.Tj[q].setZero();
    }
  });
}

using PairKernelFn = double (*)(PairKernelArgs&);

template <DampingModel D, TangentialModel T, CohesionModel C>
PairKernelFn pick_rolling(RollingModel r) {
  return r == RollingModel::none ? &pair_kernel<D, T, C, RollingModel::none>
                                 : &pair_kernel<D, T, C, RollingModel::constant>;
}
template <DampingModel D, TangentialModel T>
PairKernelFn pick_cohesion(CohesionModel c, RollingModel r) {
  switch (c) {
    case CohesionModel::none:
      return pick_rolling<D, T, CohesionModel::none>(r);
    case CohesionModel::contact:
      return pick_rolling<D, T, CohesionModel::contact>(r);
    default:
      return pick_rolling<D, T, CohesionModel::bond>(r);
  }
}
template <DampingModel D>
PairKernelFn pick_tangential(const ContactModel& m) {
  return m.tangential == TangentialModel::none
             ? pick_cohesion<D, TangentialModel::none>(m.cohesion, m.rolling)
             : pick_cohesion<D, TangentialModel::history>(m.cohesion, m.rolling);
}
PairKernelFn pick_pair_kernel(const ContactModel& m) {
  return m.damping == DampingModel::none ? pick_tangential<DampingModel::none>(m)
                                         : pick_tangential<DampingModel::viscous>(m);
}

// Particle-wall contacts use the same law with the wall as an infinitely
// heavy, non-rotating partner.
template <DampingModel D, TangentialModel T, CohesionModel C, RollingModel R>
void wall_kernel(const ParticleStore& p, Wall& w, const std::vector<PairConstants>& table,
                 std::size_t nmat, NormalModel normal, double dt, std::vector<Vec3>& F,
                 std::vector<Vec3>& Tq, std::vector<double>& kn_out, std::vector<double>& eta_out) {
  parallel_for(std::int64_t(w.cand.size()), [&](std::int64_t q) {
    const Index i = w.cand[q];
    const WallGeometryHit h = w.hit(p.x[i], p.r[i]);
    F[q].setZero();
    Tq[q].setZero();
    kn_out[q] = eta_out[q] = 0.0;
    if (h.delta <= 0.0) {
      w.flags[q] = 0;
      w.shear[q].setZero();
      return;
    }
    const PairConstants& pc = table[p.material[i] * nmat + w.material];
    const double r = p.r[i];
    ContactInput in;
    in.n = h.n;
    in.delta = h.delta;
    in.vc = p.v[i] + (h.arm * p.w[i]).cross(h.n) - w.velocity;
    in.spin_n = 0.0;
    in.w_rel = p.w[i];
    in.area = surface_interface_area(r);
    in.kn = surface_normal_stiffness(pc, normal, r);
    in.m_eff = p.inv_m[i] > 0 ? p.m[i] : 0.0;
    in.r_eff = r;
    ContactOutput out;
    std::uint8_t flags = w.flags[q] & kTouching;  // walls never bond
    evaluate_contact<D, T, C == CohesionModel::bond ? CohesionModel::none : C, R>(
        in, pc, dt, w.shear[q], flags, 0.0, out);
    w.flags[q] = flags | kTouching;
    F[q] = out.force;
    Tq[q] = h.arm * out.torque_i_per_arm + out.rolling_torque;
    kn_out[q] = in.kn;
    // The dashpot, for the servos (World::move_walls_and_servos).
    eta_out[q] = D == DampingModel::viscous ? 2.0 * pc.beta_n * std::sqrt(in.kn * in.m_eff) : 0.0;
  });
}

template <DampingModel D, TangentialModel T, CohesionModel C, RollingModel R>
struct WallKernel {
  static constexpr auto run = &wall_kernel<D, T, C, R>;
};

}  // namespace

void World::compute_pair_forces() {
  // Pass 1: keep the pairs that interact (touching or bonded), in list order;
  // clear the history of contacts that were lost.
  const std::int64_t npairs = std::int64_t(nl.size());
  const int nth = omp_get_max_threads();
  auto& local = active_per_thread_;
  if (int(local.size()) < nth) local.resize(nth);
  const PeriodicAxis per = periodic;
  const bool is_periodic = per.on();
  parallel_slabs(npairs, kParallelMin, [&](int t, int nt) {
    const std::int64_t lo = npairs * t / nt, hi = npairs * (t + 1) / nt;
    auto& out = local[t];
    out.clear();
    for (std::int64_t k = lo; k < hi; ++k) {
      const Index i = nl.pi[k], j = nl.pj[k];
      // Frozen far field: two frozen grains cannot move apart, so their
      // contact keeps its history and needs no force.
      if (skip_frozen_pairs && p.mobility[i] == Mobility::fixed && p.mobility[j] == Mobility::fixed)
        continue;
      const double s = p.r[i] + p.r[j];
      std::uint8_t& fl = nl.history.flags[k];
      Vec3 d = p.x[j] - p.x[i];
      if (is_periodic) per.fold(d);
      if (d.squaredNorm() < s * s || (fl & kBonded)) {
        out.push_back(Index(k));
      } else if (fl & kTouching) {
        fl = 0;
        nl.history.shear[k].setZero();
      }
    }
  });
  active_.clear();
  for (auto& l : local) {
    active_.insert(active_.end(), l.begin(), l.end());
    l.clear();
  }
  pair_force_.resize(active_.size());
  pair_torque_i_.resize(active_.size());
  pair_torque_j_.resize(active_.size());

  // Pass 2: the law on every interacting pair.
  PairKernelArgs args{p,
                      nl,
                      active_,
                      pp_table_,
                      materials.size(),
                      model.normal,
                      model.bond_reform,
                      model.bond_starts_unloaded,
                      dt,
                      pair_force_,
                      pair_torque_i_,
                      pair_torque_j_};
  const double worst = pick_pair_kernel(model)(args);
  timer.stop(Phase::pair_forces);

  // Pass 3: onto the particles, in list order (world/pair_scatter.cpp).
  scatter_pair_forces();
  timer.stop(Phase::scatter);
  if (worst > 0.5) {
    std::size_t bad = 0;
    double most = 0;
    for (std::size_t q = 0; q < active_.size(); ++q) {
      const Index k = active_[q];
      const Index i = nl.pi[k], j = nl.pj[k];
      const double rel = (p.r[i] + p.r[j] - branch(i, j).norm()) / std::min(p.r[i], p.r[j]);
      if (rel > most) most = rel, bad = k;
    }
    throw InstabilityError(
        "unstable at step " + std::to_string(step_count) + " (t = " + std::to_string(time) +
        " s): particles " + std::to_string(p.id[nl.pi[bad]]) + " and " +
        std::to_string(p.id[nl.pj[bad]]) + " overlap by " + std::to_string(most) +
        " of the smaller radius (limit 0.5). The time step is too large for the stiffness and "
        "impact speed, or the contacts are too soft for the load.");
  }
}

void World::compute_wall_forces() {
  using Fn = void (*)(const ParticleStore&, Wall&, const std::vector<PairConstants>&, std::size_t,
                      NormalModel, double, std::vector<Vec3>&, std::vector<Vec3>&,
                      std::vector<double>&, std::vector<double>&);
  const Fn fn = pick_surface_kernel<Fn, WallKernel>(model);
  std::vector<Vec3>& F = wall_force_;
  std::vector<Vec3>& T = wall_torque_;
  std::vector<double>& kn = wall_kn_;
  std::vector<double>& eta = wall_eta_;
  for (auto& w : walls) {
    w.force.setZero();
    w.contact_stiffness = w.contact_damping = 0.0;
    if (!w.active) continue;
    F.resize(w.cand.size());
    T.resize(w.cand.size());
    kn.resize(w.cand.size());
    eta.resize(w.cand.size());
    fn(p, w, pw_table_, materials.size(), model.normal, dt, F, T, kn, eta);
    for (std::size_t q = 0; q < w.cand.size(); ++q) {
      const Index i = w.cand[q];
      p.f[i] += F[q];
      p.t[i] += T[q];
      w.force -= F[q];
      w.contact_stiffness += kn[q];
      w.contact_damping += eta[q];
    }
  }
  timer.stop(Phase::wall_forces);
}

}  // namespace terron
