// The pair-law kernels (world/pair_kernels.hpp): one pair at a time for every
// model, kLanes at a time (contact/law_batch.hpp) for the history spring without
// rolling resistance. Each pair's result depends on its own inputs only, so the
// bits do not depend on the thread count or on which kernel ran it.
#include "world/pair_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "contact/interface.hpp"
#include "contact/law.hpp"
#include "contact/law_batch.hpp"
#include "core/parallel.hpp"

namespace terron {

namespace {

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
      a.nl.history.bond_damage[k] = 0.0;
    }
    ContactOutput out;
    const BondYield yield{&a.nl.history.delta0[k], &a.nl.history.bond_damage[k]};
    if (evaluate_contact<D, T, C, R>(in, pc, a.dt, a.nl.history.shear[k], flags,
                                     a.nl.history.delta0[k], out, yield)) {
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
PairKernelFn pick_scalar_kernel(const ContactModel& m) {
  return m.damping == DampingModel::none ? pick_tangential<DampingModel::none>(m)
                                         : pick_tangential<DampingModel::viscous>(m);
}

// The pairs of one batch and their inputs, lane by lane; pairs past the batch's
// end repeat its first pair (computed, never stored). Lanes are built from
// scalar loads in registers: scalar stores read back as one vector would
// stall on store forwarding.
struct PairLanes {
  Index k[kLanes], i[kLanes], j[kLanes];
  Lanes3 dx, vi, vj, wi, wj;
  Lanes ri, rj, inv_mi, inv_mj, mi, mj, k_coef;
  Lanes ai, aj, rmin;  // the contact point's arms from i and j, the smaller radius
  ContactLanes law;
};

// A vector of f(0), ..., f(kLanes - 1), built in registers.
template <class F, std::size_t... L>
inline Lanes lanes_from(F f, std::index_sequence<L...>) {
  return Lanes{f(L)...};
}
template <class F>
inline Lanes lanes_from(F f) {
  return lanes_from(f, std::make_index_sequence<kLanes>{});
}
inline Lanes3 lanes_of(const std::vector<Vec3>& v, const Index* at) {
  return {lanes_from([&](std::size_t l) { return v[at[l]].x(); }),
          lanes_from([&](std::size_t l) { return v[at[l]].y(); }),
          lanes_from([&](std::size_t l) { return v[at[l]].z(); })};
}
inline Lanes lanes_of(const std::vector<double>& v, const Index* at) {
  return lanes_from([&](std::size_t l) { return v[at[l]]; });
}
template <class Field>
inline Lanes lanes_of(const PairConstants* const* pc, Field field) {
  return lanes_from([&](std::size_t l) { return pc[l]->*field; });
}

// The material pair's constants in each lane; where the batch's pairs share one
// material pair (every pair of a one-material soil), broadcast once. pair_row: each
// lane's row of the table, material i * materials + material j (exact in a double).
inline void set_constant_lanes(const PairKernelArgs& a, Lanes pair_row, PairLanes& g) {
  const LaneMask same = pair_row == pair_row[0];
  bool shared = true;
  for (int l = 1; l < kLanes; ++l) shared = shared && same[l];
  if (shared) [[likely]] {
    const PairConstants& c = a.table[std::size_t(pair_row[0])];
    g.k_coef = Lanes{} + c.k_coef, g.law.ks_ratio = Lanes{} + c.ks_ratio;
    g.law.beta_n = Lanes{} + c.beta_n, g.law.beta_s = Lanes{} + c.beta_s;
    g.law.tan_phi = Lanes{} + c.tan_phi, g.law.cohesion = Lanes{} + c.cohesion;
    g.law.tensile = Lanes{} + c.tensile;
    return;
  }
  const PairConstants* pc[kLanes];
  for (int l = 0; l < kLanes; ++l) pc[l] = &a.table[std::size_t(pair_row[l])];
  g.k_coef = lanes_of(pc, &PairConstants::k_coef);
  g.law.ks_ratio = lanes_of(pc, &PairConstants::ks_ratio);
  g.law.beta_n = lanes_of(pc, &PairConstants::beta_n);
  g.law.beta_s = lanes_of(pc, &PairConstants::beta_s);
  g.law.tan_phi = lanes_of(pc, &PairConstants::tan_phi);
  g.law.cohesion = lanes_of(pc, &PairConstants::cohesion);
  g.law.tensile = lanes_of(pc, &PairConstants::tensile);
}

// Field f of the records of particles at[0..kLanes), lane by lane: kLanes
// records' blocks of kLanes fields, one vector load each, transposed.
struct RecordLanes {
  Lanes field[PairRecord::count];
};
inline void record_lanes(const std::vector<PairRecord>& records, const Index* at,
                         RecordLanes& out) {
  for (int b = 0; b < PairRecord::count / kLanes; ++b)
    record_block_lanes(records, at, b, out.field + b * kLanes);
}

// From the store's arrays, a scalar load a field and lane: where the records
// would not stay in cache (World::pair_records_up_to).
inline __attribute__((always_inline)) void gather_from_store(const PairKernelArgs& a,
                                                             PairLanes& g) {
  const ParticleStore& p = a.p;
  g.dx = lanes_of(p.x, g.j) - lanes_of(p.x, g.i);  // p.x[j] - p.x[i], as the scalar kernel
  g.vi = lanes_of(p.v, g.i), g.vj = lanes_of(p.v, g.j);
  g.wi = lanes_of(p.w, g.i), g.wj = lanes_of(p.w, g.j);
  g.ri = lanes_of(p.r, g.i), g.rj = lanes_of(p.r, g.j);
  g.inv_mi = lanes_of(p.inv_m, g.i), g.inv_mj = lanes_of(p.inv_m, g.j);
  g.mi = lanes_of(p.m, g.i), g.mj = lanes_of(p.m, g.j);
  set_constant_lanes(a, lanes_from([&](std::size_t l) {
                       return double(p.material[g.i[l]] * a.nmat + p.material[g.j[l]]);
                     }),
                     g);
}

// From the particles' records (PairRecord): two blocks of vector loads a side.
inline __attribute__((always_inline)) void gather_from_records(const PairKernelArgs& a,
                                                               PairLanes& g) {
  RecordLanes ri, rj;
  record_lanes(*a.records, g.i, ri);
  record_lanes(*a.records, g.j, rj);
  using R = PairRecord;
  g.dx = Lanes3{rj.field[R::x], rj.field[R::y], rj.field[R::z]} -
         Lanes3{ri.field[R::x], ri.field[R::y], ri.field[R::z]};
  g.vi = {ri.field[R::vx], ri.field[R::vy], ri.field[R::vz]};
  g.vj = {rj.field[R::vx], rj.field[R::vy], rj.field[R::vz]};
  g.wi = {ri.field[R::wx], ri.field[R::wy], ri.field[R::wz]};
  g.wj = {rj.field[R::wx], rj.field[R::wy], rj.field[R::wz]};
  g.ri = ri.field[R::r], g.rj = rj.field[R::r];
  g.inv_mi = ri.field[R::inv_m], g.inv_mj = rj.field[R::inv_m];
  g.mi = ri.field[R::m], g.mj = rj.field[R::m];
  set_constant_lanes(a, ri.field[R::material] * double(a.nmat) + rj.field[R::material], g);
}

// Out of line on purpose: inlined into the kernel with both of its sources, it
// left the law short of registers (the compression lab case 10 % slower).
__attribute__((noinline)) void gather_lanes(const PairKernelArgs& a, std::int64_t q0, int m,
                                            PairLanes& g) {
  for (int l = 0; l < kLanes; ++l) {
    const Index k = a.active[q0 + (l < m ? l : 0)];
    g.k[l] = k, g.i[l] = a.nl.pi[k], g.j[l] = a.nl.pj[k];
  }
  if (a.records)
    gather_from_records(a, g);
  else
    gather_from_store(a, g);
  if (a.nl.periodic.on()) [[unlikely]] {
    const PeriodicAxis& per = a.nl.periodic;
    for (int l = 0; l < kLanes; ++l) {
      Vec3 d(g.dx.x[l], g.dx.y[l], g.dx.z[l]);
      fold_periodic(d, per);
      g.dx.x[l] = d.x(), g.dx.y[l] = d.y(), g.dx.z[l] = d.z();
    }
  }
}

// The scalar kernel's ContactInput, kLanes pairs at once, in its operation order.
inline void contact_geometry(NormalModel normal, PairLanes& g) {
  ContactLanes& in = g.law;
  const Lanes d = lane_sqrt(squared_norm(g.dx));
  in.n = g.dx / d;
  in.delta = g.ri + g.rj - d;
  g.ai = g.ri - 0.5 * in.delta, g.aj = g.rj - 0.5 * in.delta;
  in.vc = (g.vi - g.vj) + cross(g.ai * g.wi + g.aj * g.wj, in.n);
  in.spin_n = 0.5 * dot(g.wi + g.wj, in.n);
  g.rmin = g.rj < g.ri ? g.rj : g.ri;  // std::min(ri, rj)
  in.area = M_PI * g.rmin * g.rmin;
  in.kn = normal == NormalModel::hentz ? g.k_coef * in.area / (g.ri + g.rj) : g.k_coef;
  const Lanes inv_sum = g.inv_mi + g.inv_mj;
  in.m_eff = inv_sum > 0.0 ? 1.0 / inv_sum : 0.5 * (g.mi + g.mj);
}

// The pair law kLanes pairs at a time (contact/law_batch.hpp); the same bits as
// pair_kernel<D, history, C, none>.
template <DampingModel D, CohesionModel C>
double pair_kernel_lanes(PairKernelArgs& a) {
  const std::int64_t n = std::int64_t(a.active.size());
  auto& hist = a.nl.history;
  // Shared among the threads at as many pairs as the one-at-a-time kernel (kParallelMin
  // pairs, not batches: counted in batches, a 20,000-sphere bed's 33,000 pairs ran on one
  // thread with eight lanes, BENCHMARKS.md).
  const std::int64_t batches = (n + kLanes - 1) / kLanes;
  const std::int64_t share_at = kParallelMin / kLanes;
  // On one thread the batches run in list order, so each pair's force can go onto
  // its particles at once: the scatter's sums in its order, without the buffers.
  const bool direct = a.f && !use_threads(batches, share_at);
  a.scattered = direct;
  const auto one_batch = [&](std::int64_t b, double& worst) {
    const std::int64_t q0 = b * kLanes;
    const int m = int(std::min<std::int64_t>(kLanes, n - q0));
    PairLanes g;
    gather_lanes(a, q0, m, g);
    contact_geometry(a.normal, g);
    HistoryLanes h;
    for (int l = 0; l < kLanes; ++l) {
      const Index k = g.k[l];
      std::uint8_t& flags = hist.flags[k];
      if (C == CohesionModel::bond && a.reform && l < m && g.law.delta[l] > 0 &&
          !(flags & (kTouching | kBonded)) && g.law.tensile[l] > 0) {
        flags |= kBonded;
        hist.delta0[k] = a.unloaded ? g.law.delta[l] : 0.0;
        hist.bond_damage[k] = 0.0;
      }
      const Vec3& s = hist.shear[k];
      h.shear.x[l] = s.x(), h.shear.y[l] = s.y(), h.shear.z[l] = s.z();
      h.delta0[l] = hist.delta0[k];
      h.bonded[l] = (flags & kBonded) ? -1 : 0;
    }
    const LaneMask present = lanes_from([](std::size_t l) { return double(l); }) < double(m);
    const OutputLanes out = evaluate_contact_lanes<D, C>(g.law, a.dt, present, h);
    const Lanes3 ti = g.ai * out.torque_i_per_arm + Lanes3{},
                 tj = g.aj * out.torque_i_per_arm - Lanes3{};
    const Lanes overlap = g.law.delta / g.rmin;
    for (int l = 0; l < m; ++l) {
      const std::int64_t q = q0 + l;
      const Index k = g.k[l];
      std::uint8_t& flags = hist.flags[k];
      Vec3 f = Vec3::Zero(), t_i = Vec3::Zero(), t_j = Vec3::Zero();
      if (out.interacting[l]) {
        if (C == CohesionModel::bond && !h.bonded[l]) flags &= std::uint8_t(~kBonded);
        flags |= kTouching;
        hist.shear[k] = Vec3(h.shear.x[l], h.shear.y[l], h.shear.z[l]);
        f = Vec3(out.force.x[l], out.force.y[l], out.force.z[l]);
        t_i = Vec3(ti.x[l], ti.y[l], ti.z[l]);
        t_j = Vec3(tj.x[l], tj.y[l], tj.z[l]);
        worst = std::max(worst, overlap[l]);
      } else {
        flags = 0;
        hist.shear[k].setZero();
      }
      if (direct) {
        // The serial scatter's additions (world/pair_scatter.cpp), zeros included
        // (+0 turns a -0 sum into +0 there too), in its order: pair by pair.
        const Index i = g.i[l], j = g.j[l];
        (*a.f)[i] += f, (*a.f)[j] -= f;
        (*a.t)[i] += t_i, (*a.t)[j] += t_j;
      } else {
        a.F[q] = f, a.Ti[q] = t_i, a.Tj[q] = t_j;
      }
    }
  };
  return parallel_max(batches, one_batch, share_at);
}

template <DampingModel D>
PairKernelFn pick_lanes_cohesion(CohesionModel c) {
  switch (c) {
    case CohesionModel::none:
      return &pair_kernel_lanes<D, CohesionModel::none>;
    case CohesionModel::contact:
      return &pair_kernel_lanes<D, CohesionModel::contact>;
    default:
      return &pair_kernel_lanes<D, CohesionModel::bond>;
  }
}

}  // namespace

bool lane_kernel_covers(const ContactModel& m) {
  return m.tangential == TangentialModel::history && m.rolling == RollingModel::none;
}

void write_pair_records(const ParticleStore& p, std::vector<PairRecord>& records) {
  const std::int64_t n = std::int64_t(p.size());
  records.resize(std::size_t(n));
  parallel_for(n, [&](std::int64_t i) { write_pair_record(p, std::size_t(i), records[i]); });
}

PairKernelFn pick_pair_kernel(const ContactModel& m, bool lanes) {
  if (!lanes || !lane_kernel_covers(m)) return pick_scalar_kernel(m);
  return m.damping == DampingModel::none ? pick_lanes_cohesion<DampingModel::none>(m.cohesion)
                                         : pick_lanes_cohesion<DampingModel::viscous>(m.cohesion);
}

}  // namespace terron
