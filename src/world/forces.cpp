// Contact force phases of World::step. The law is instantiated for the
// scenario's combination of sub-models and chosen once per step, never per
// contact. Forces are computed per pair in parallel and scattered onto
// particles in one fixed serial order, so the result is bitwise the same for
// any thread count.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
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

template <DampingModel D, TangentialModel T, CohesionModel C, RollingModel R>
double pair_kernel(PairKernelArgs& a) {
  const auto& p = a.p;
  double worst = 0.0;  // largest overlap relative to the smaller radius
  const std::int64_t n = std::int64_t(a.active.size());
#pragma omp parallel for schedule(static) reduction(max : worst) if (n > kParallelMin)
  for (std::int64_t q = 0; q < n; ++q) {
    const Index k = a.active[q];
    const Index i = a.nl.pi[k], j = a.nl.pj[k];
    const PairConstants& pc = a.table[p.material[i] * a.nmat + p.material[j]];
    const Vec3 dx = p.x[j] - p.x[i];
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
    in.area = M_PI * rmin * rmin;
    in.kn = a.normal == NormalModel::hentz ? pc.k_coef * in.area / (ri + rj) : pc.k_coef;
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
  }
  return worst;
}

// The most common law (viscous damping, tangential history, no cohesion, no
// rolling) on blocks of 64 touching pairs: gathered into block arrays, the
// same equations as evaluate_contact (law.hpp) under `omp simd`, written
// back. About twice as fast as the scalar law (BENCHMARKS.md); a test holds
// it to the scalar law to round-off (tests/test_blocked_kernel.cpp).
constexpr int kBlock = 64;
double pair_kernel_blocked(PairKernelArgs& a) {
  const auto& p = a.p;
  const std::int64_t n = std::int64_t(a.active.size());
  const double* X = p.x[0].data();
  const double* V = p.v[0].data();
  const double* W = p.w[0].data();
  const double* R = p.r.data();
  const double* IM = p.inv_m.data();
  const double* M = p.m.data();
  double* S = a.nl.history.shear.empty() ? nullptr : a.nl.history.shear[0].data();
  const Index* PI = a.nl.pi.data();
  const Index* PJ = a.nl.pj.data();
  const Index* ACT = a.active.data();
  double* F = a.F.empty() ? nullptr : a.F[0].data();
  double* TI = a.Ti.empty() ? nullptr : a.Ti[0].data();
  double* TJ = a.Tj.empty() ? nullptr : a.Tj[0].data();
  const double dt = a.dt;
  const bool single = a.nmat == 1;
  double worst = 0.0;
  const std::int64_t nb = (n + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static) reduction(max : worst) if (n > kParallelMin)
  for (std::int64_t b = 0; b < nb; ++b) {
    alignas(64) double dx[3][kBlock], dv[3][kBlock], wi[3][kBlock], wj[3][kBlock], sh[3][kBlock];
    alignas(64) double ri[kBlock], rj[kBlock], imi[kBlock], imj[kBlock], msum[kBlock];
    alignas(64) double kc[kBlock], ksr[kBlock], bn[kBlock], bs[kBlock], mu[kBlock];
    alignas(64) double fo[3][kBlock], ti[3][kBlock], tj[3][kBlock];
    const std::int64_t q0 = b * kBlock;
    const int m = int(std::min<std::int64_t>(kBlock, n - q0));
    for (int l = 0; l < m; ++l) {
      const Index k = ACT[q0 + l];
      const Index i = PI[k], j = PJ[k];
      for (int c = 0; c < 3; ++c) {
        dx[c][l] = X[3 * j + c] - X[3 * i + c];
        dv[c][l] = V[3 * i + c] - V[3 * j + c];
        wi[c][l] = W[3 * i + c];
        wj[c][l] = W[3 * j + c];
        sh[c][l] = S[3 * k + c];
      }
      ri[l] = R[i];
      rj[l] = R[j];
      imi[l] = IM[i];
      imj[l] = IM[j];
      msum[l] = M[i] + M[j];
      const PairConstants& pc =
          single ? a.table[0] : a.table[p.material[i] * a.nmat + p.material[j]];
      kc[l] = pc.k_coef;
      ksr[l] = pc.ks_ratio;
      bn[l] = pc.beta_n;
      bs[l] = pc.beta_s;
      mu[l] = pc.tan_phi;
    }
    const bool hentz = a.normal == NormalModel::hentz;
#pragma omp simd reduction(max : worst)
    for (int l = 0; l < m; ++l) {
      const double d = std::sqrt(dx[0][l] * dx[0][l] + dx[1][l] * dx[1][l] + dx[2][l] * dx[2][l]);
      const double invd = 1.0 / d;
      const double nx = dx[0][l] * invd, ny = dx[1][l] * invd, nz = dx[2][l] * invd;
      const double delta = ri[l] + rj[l] - d;
      const double ai = ri[l] - 0.5 * delta, aj = rj[l] - 0.5 * delta;
      // vc = v_i - v_j + (ai w_i + aj w_j) x n
      const double ox = ai * wi[0][l] + aj * wj[0][l];
      const double oy = ai * wi[1][l] + aj * wj[1][l];
      const double oz = ai * wi[2][l] + aj * wj[2][l];
      const double vcx = dv[0][l] + (oy * nz - oz * ny);
      const double vcy = dv[1][l] + (oz * nx - ox * nz);
      const double vcz = dv[2][l] + (ox * ny - oy * nx);
      const double spin = 0.5 * ((wi[0][l] + wj[0][l]) * nx + (wi[1][l] + wj[1][l]) * ny +
                                 (wi[2][l] + wj[2][l]) * nz);
      const double rmin = std::min(ri[l], rj[l]);
      const double kn = hentz ? kc[l] * M_PI * rmin * rmin / (ri[l] + rj[l]) : kc[l];
      const double inv_sum = imi[l] + imj[l];
      const double meff = inv_sum > 0 ? 1.0 / inv_sum : 0.5 * msum[l];  // as the scalar law
      const double ks = ksr[l] * kn;
      const double vn = vcx * nx + vcy * ny + vcz * nz;
      const double fn_el = kn * delta;
      const double fn_damp = 2.0 * bn[l] * std::sqrt(kn * meff) * vn;
      const double eta_s = 2.0 * bs[l] * std::sqrt(ks * meff);
      const double vtx = vcx - vn * nx, vty = vcy - vn * ny, vtz = vcz - vn * nz;
      double sx = sh[0][l], sy = sh[1][l], sz = sh[2][l];
      const double old2 = sx * sx + sy * sy + sz * sz;
      {
        const double sn = sx * nx + sy * ny + sz * nz;
        double px = sx - sn * nx, py = sy - sn * ny, pz = sz - sn * nz;
        const double th = spin * dt;
        const double cx = ny * pz - nz * py, cy = nz * px - nx * pz, cz = nx * py - ny * px;
        px += th * cx;
        py += th * cy;
        pz += th * cz;
        const double new2 = px * px + py * py + pz * pz;
        const double sc = (old2 > 0.0 && new2 > 0.0) ? std::sqrt(old2 / (new2 > 0.0 ? new2 : 1.0)) : 0.0;
        sx = px * sc;
        sy = py * sc;
        sz = pz * sc;
      }
      sx -= ks * dt * vtx;
      sy -= ks * dt * vty;
      sz -= ks * dt * vtz;
      double ftx = sx - eta_s * vtx, fty = sy - eta_s * vty, ftz = sz - eta_s * vtz;
      const double cap = std::max(fn_el, 0.0) * mu[l];
      const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
      const bool slip = ft2 > cap * cap;
      const double f = slip ? cap / std::sqrt(slip ? ft2 : 1.0) : 1.0;
      ftx *= f;
      fty *= f;
      ftz *= f;
      sx = slip ? ftx : sx;
      sy = slip ? fty : sy;
      sz = slip ? ftz : sz;
      sh[0][l] = sx;
      sh[1][l] = sy;
      sh[2][l] = sz;
      const double fn = fn_el + fn_damp;
      fo[0][l] = -fn * nx + ftx;
      fo[1][l] = -fn * ny + fty;
      fo[2][l] = -fn * nz + ftz;
      const double tx = ny * ftz - nz * fty, ty = nz * ftx - nx * ftz, tz = nx * fty - ny * ftx;
      ti[0][l] = ai * tx;
      ti[1][l] = ai * ty;
      ti[2][l] = ai * tz;
      tj[0][l] = aj * tx;
      tj[1][l] = aj * ty;
      tj[2][l] = aj * tz;
      worst = std::max(worst, delta / rmin);
    }
    for (int l = 0; l < m; ++l) {
      const std::int64_t q = q0 + l;
      const Index k = ACT[q];
      for (int c = 0; c < 3; ++c) {
        S[3 * k + c] = sh[c][l];
        F[3 * q + c] = fo[c][l];
        TI[3 * q + c] = ti[c][l];
        TJ[3 * q + c] = tj[c][l];
      }
      a.nl.history.flags[k] |= kTouching;
    }
  }
  return worst;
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
PairKernelFn pick_pair_kernel(const ContactModel& m, bool allow_blocked) {
  if (allow_blocked && m.damping == DampingModel::viscous &&
      m.tangential == TangentialModel::history && m.cohesion == CohesionModel::none &&
      m.rolling == RollingModel::none)
    return &pair_kernel_blocked;
  return m.damping == DampingModel::none ? pick_tangential<DampingModel::none>(m)
                                         : pick_tangential<DampingModel::viscous>(m);
}

// Particle-wall contacts use the same law with the wall as an infinitely
// heavy, non-rotating partner.
template <DampingModel D, TangentialModel T, CohesionModel C, RollingModel R>
void wall_kernel(const ParticleStore& p, Wall& w, const std::vector<PairConstants>& table,
                 std::size_t nmat, NormalModel normal, double dt, std::vector<Vec3>& F,
                 std::vector<Vec3>& Tq, std::vector<double>& kn_out) {
  const std::int64_t n = std::int64_t(w.cand.size());
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (std::int64_t q = 0; q < n; ++q) {
    const Index i = w.cand[q];
    const WallGeometryHit h = w.hit(p.x[i], p.r[i]);
    F[q].setZero();
    Tq[q].setZero();
    kn_out[q] = 0.0;
    if (h.delta <= 0.0) {
      w.flags[q] = 0;
      w.shear[q].setZero();
      continue;
    }
    const PairConstants& pc = table[p.material[i] * nmat + w.material];
    const double r = p.r[i];
    ContactInput in;
    in.n = h.n;
    in.delta = h.delta;
    in.vc = p.v[i] + (h.arm * p.w[i]).cross(h.n) - w.velocity;
    in.spin_n = 0.0;
    in.w_rel = p.w[i];
    in.area = M_PI * r * r;
    in.kn = normal == NormalModel::hentz ? pc.k_coef * M_PI * r : pc.k_coef;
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
  }
}

}  // namespace

void World::compute_pair_forces() {
  // Pass 1: keep the pairs that interact (touching or bonded), in list order;
  // clear the history of contacts that were lost.
  const std::int64_t npairs = std::int64_t(nl.size());
  const int nth = omp_get_max_threads();
  auto& local = active_per_thread_;
  if (int(local.size()) < nth) local.resize(nth);
#pragma omp parallel num_threads(nth) if (npairs > kParallelMin)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const std::int64_t lo = npairs * t / nt, hi = npairs * (t + 1) / nt;
    auto& out = local[t];
    out.clear();
    for (std::int64_t k = lo; k < hi; ++k) {
      const Index i = nl.pi[k], j = nl.pj[k];
      const double s = p.r[i] + p.r[j];
      std::uint8_t& fl = nl.history.flags[k];
      if ((p.x[j] - p.x[i]).squaredNorm() < s * s || (fl & kBonded)) {
        out.push_back(Index(k));
      } else if (fl & kTouching) {
        fl = 0;
        nl.history.shear[k].setZero();
      }
    }
  }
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
  const double worst = pick_pair_kernel(model, blocked_kernel)(args);
  timer.stop(Phase::pair_forces);

  // Pass 3: scatter in list order.
  for (std::size_t q = 0; q < active_.size(); ++q) {
    const Index k = active_[q];
    const Index i = nl.pi[k], j = nl.pj[k];
    p.f[i] += pair_force_[q];
    p.f[j] -= pair_force_[q];
    p.t[i] += pair_torque_i_[q];
    p.t[j] += pair_torque_j_[q];
  }
  timer.stop(Phase::scatter);
  if (worst > 0.5) {
    std::size_t bad = 0;
    double most = 0;
    for (std::size_t q = 0; q < active_.size(); ++q) {
      const Index k = active_[q];
      const Index i = nl.pi[k], j = nl.pj[k];
      const double rel = (p.r[i] + p.r[j] - (p.x[j] - p.x[i]).norm()) / std::min(p.r[i], p.r[j]);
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
  using Fn =
      void (*)(const ParticleStore&, Wall&, const std::vector<PairConstants>&, std::size_t,
               NormalModel, double, std::vector<Vec3>&, std::vector<Vec3>&, std::vector<double>&);
  Fn fn;
  const bool damp = model.damping == DampingModel::viscous;
  const bool tang = model.tangential == TangentialModel::history;
  const bool coh = model.cohesion != CohesionModel::none;
  const bool roll = model.rolling == RollingModel::constant;
  // Walls see cohesion as adhesion in the cap ("contact"), never as bonds.
  constexpr auto N = CohesionModel::none, K = CohesionModel::contact;
  constexpr auto DN = DampingModel::none, DV = DampingModel::viscous;
  constexpr auto TN = TangentialModel::none, TH = TangentialModel::history;
  constexpr auto RN = RollingModel::none, RC = RollingModel::constant;
  const int code = (damp << 3) | (tang << 2) | (coh << 1) | int(roll);
  static const Fn table[16] = {
      wall_kernel<DN, TN, N, RN>, wall_kernel<DN, TN, N, RC>, wall_kernel<DN, TN, K, RN>,
      wall_kernel<DN, TN, K, RC>, wall_kernel<DN, TH, N, RN>, wall_kernel<DN, TH, N, RC>,
      wall_kernel<DN, TH, K, RN>, wall_kernel<DN, TH, K, RC>, wall_kernel<DV, TN, N, RN>,
      wall_kernel<DV, TN, N, RC>, wall_kernel<DV, TN, K, RN>, wall_kernel<DV, TN, K, RC>,
      wall_kernel<DV, TH, N, RN>, wall_kernel<DV, TH, N, RC>, wall_kernel<DV, TH, K, RN>,
      wall_kernel<DV, TH, K, RC>};
  fn = table[code];
  std::vector<Vec3>& F = wall_force_;
  std::vector<Vec3>& T = wall_torque_;
  std::vector<double>& kn = wall_kn_;
  for (auto& w : walls) {
    w.force.setZero();
    w.contact_stiffness = 0.0;
    if (!w.active) continue;
    F.resize(w.cand.size());
    T.resize(w.cand.size());
    kn.resize(w.cand.size());
    fn(p, w, pw_table_, materials.size(), model.normal, dt, F, T, kn);
    for (std::size_t q = 0; q < w.cand.size(); ++q) {
      const Index i = w.cand[q];
      p.f[i] += F[q];
      p.t[i] += T[q];
      w.force -= F[q];
      w.contact_stiffness += kn[q];
    }
  }
  timer.stop(Phase::wall_forces);
}

}  // namespace terron
