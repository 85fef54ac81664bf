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
#include "world/pair_kernels.hpp"
#include "world/world.hpp"

namespace terron {

namespace {

// Pass 1 of the pair forces on the listed pairs [lo, hi): writes the pairs that
// interact (touching or bonded) to out in list order, returns how many, and
// clears the history of contacts that were lost. The arrays are read through
// local pointers and the scene's switches are template arguments: through the
// containers, every store (out, the history) made the compiler reload them all.
struct InContactPass {
  NeighbourList& nl;
  const ParticleStore& p;
  PeriodicAxis per;
};

template <bool Periodic, bool SkipFrozen>
std::size_t keep_interacting(const InContactPass& a, std::int64_t lo, std::int64_t hi, Index* out) {
  const Index* pi = a.nl.pi.data();
  const Index* pj = a.nl.pj.data();
  std::uint8_t* flags = a.nl.history.flags.data();
  Vec3* shear = a.nl.history.shear.data();
  const Vec3* x = a.p.x.data();
  const double* r = a.p.r.data();
  const Mobility* mobility = a.p.mobility.data();
  std::size_t kept = 0;
  for (std::int64_t k = lo; k < hi; ++k) {
    const Index i = pi[k], j = pj[k];
    // Frozen far field: two frozen grains cannot move apart, so their
    // contact keeps its history and needs no force.
    if (SkipFrozen && mobility[i] == Mobility::fixed && mobility[j] == Mobility::fixed) continue;
    const double s = r[i] + r[j];
    Vec3 d = x[j] - x[i];
    if (Periodic) a.per.fold(d);
    // Without a branch on whether the pair touches: about a third of the listed
    // pairs do, in no order a predictor can learn; the mispredictions were the
    // pass's largest cost (the pair forces 1.43x faster without them, BENCHMARKS.md).
    // Only a contact just lost branches.
    const std::uint8_t fl = flags[k];
    const bool keep = (d.squaredNorm() < s * s) | bool(fl & kBonded);
    out[kept] = Index(k);
    kept += keep;
    // Touching before and not now, as one integer test (a && of the two
    // became a branch on `keep` again).
    if (int(fl & kTouching) - int(keep) > 0) [[unlikely]] {
      flags[k] = 0;
      shear[k].setZero();
    }
  }
  return kept;
}

// keep_interacting<false, false> kLanes listed pairs at a time, the positions and
// radii from the particles' records (world/pair_kernels.hpp): the same test in the
// same operations ((dx^2 + dy^2) + dz^2 < (r_i + r_j)^2), so the same pairs in the
// same order; the scalar loop 35 instructions a pair, 10 % of the compression lab case.
std::size_t keep_interacting_lanes(const InContactPass& a, const std::vector<PairRecord>& records,
                                   std::int64_t lo, std::int64_t hi, Index* out) {
  const Index* pi = a.nl.pi.data();
  const Index* pj = a.nl.pj.data();
  std::uint8_t* flags = a.nl.history.flags.data();
  Vec3* shear = a.nl.history.shear.data();
  std::size_t kept = 0;
  std::int64_t k0 = lo;
  for (; k0 + kLanes <= hi; k0 += kLanes) {
    Lanes at_i[kLanes], at_j[kLanes];  // fields x, y, z, r first (PairRecord)
    record_block_lanes(records, pi + k0, 0, at_i);
    record_block_lanes(records, pj + k0, 0, at_j);
    const Lanes s = at_i[PairRecord::r] + at_j[PairRecord::r];
    const Lanes3 d{at_j[PairRecord::x] - at_i[PairRecord::x],
                   at_j[PairRecord::y] - at_i[PairRecord::y],
                   at_j[PairRecord::z] - at_i[PairRecord::z]};
    const LaneMask touching = squared_norm(d) < s * s;
    typedef std::uint8_t FlagLanes __attribute__((vector_size(kLanes)));
    FlagLanes fb;
    __builtin_memcpy(&fb, flags + k0, sizeof fb);
    const LaneMask fl = __builtin_convertvector(fb, LaneMask);
    const LaneMask keep = touching | ((fl & std::int64_t(kBonded)) != 0);
    const LaneMask lost =
        ((fl & std::int64_t(kTouching)) != 0) & ~keep;  // touching before, not now
    for (int l = 0; l < kLanes; ++l) {
      out[kept] = Index(k0 + l);
      kept -= std::size_t(keep[l]);  // -1: kept
    }
    bool any_lost = false;
    for (int l = 0; l < kLanes; ++l) any_lost |= bool(lost[l]);
    if (any_lost) [[unlikely]]
      for (int l = 0; l < kLanes; ++l)
        if (lost[l]) flags[k0 + l] = 0, shear[k0 + l].setZero();
  }
  return kept + keep_interacting<false, false>(a, k0, hi, out + kept);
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
  const bool records = use_pair_records();
  if (records && !pair_records_fresh_) write_pair_records(p, pair_records_);
  parallel_slabs(npairs, kParallelMin, [&](int t, int nt) {
    const std::int64_t lo = npairs * t / nt, hi = npairs * (t + 1) / nt;
    auto& out = local[t];
    out.resize(std::size_t(hi - lo));
    const InContactPass pass{nl, p, per};
    const std::size_t kept =
        records && !is_periodic && !skip_frozen_pairs
            ? keep_interacting_lanes(pass, pair_records_, lo, hi, out.data())
        : is_periodic
            ? (skip_frozen_pairs ? keep_interacting<true, true>(pass, lo, hi, out.data())
                                 : keep_interacting<true, false>(pass, lo, hi, out.data()))
            : (skip_frozen_pairs ? keep_interacting<false, true>(pass, lo, hi, out.data())
                                 : keep_interacting<false, false>(pass, lo, hi, out.data()));
    out.resize(kept);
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
                      pair_torque_j_,
                      records ? &pair_records_ : nullptr,
                      &p.f,
                      &p.t};
  const double worst = pick_pair_kernel(model, lane_kernel())(args);
  timer.stop(Phase::pair_forces);

  // Pass 3: onto the particles, in list order (world/pair_scatter.cpp), unless the
  // kernel did it as it went.
  if (!args.scattered) scatter_pair_forces();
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
