// The contact law of law.hpp on several contacts at once, one per lane of a
// vector of kLanes doubles (GCC vector extensions: eight lanes in one AVX-512
// register where the CPU has it, four in AVX or two SSE2 halves otherwise).
// Why: the scalar law's critical path is a chain of divisions and square roots
// (the shear spring's rotation and its Coulomb rescale, about a third of its
// time); independent contacts in one vector share each of those instructions,
// and eight lanes hide more of the chain's latency than four (1.23x on the
// compression lab case, BENCHMARKS.md).
//
// Same bits as law.hpp, lane by lane: every operation is the scalar law's,
// in its order and association (IEEE +, -, *, / and sqrt round the same in
// any lane; contraction is off, CMakeLists.txt), Eigen's reductions written
// out as it evaluates them ((x0 y0 + x1 y1) + x2 y2), and each branch of the
// scalar law a lane mask that selects what that branch would have stored.
// tests/test_contact_law.cpp compares both on contacts from every branch.
//
// Covers the history spring without rolling resistance and bonds that break at
// their peak (the models every soil scenario uses); the kernels run the scalar
// law for the others (rolling resistance, softening bonds).
#pragma once
#include <cmath>
#include <cstdint>
#include <utility>

#include "contact/contact_model.hpp"
#include "contact/law.hpp"

#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace terron {

// Eight lanes where the CPU has AVX-512 (one register a value), four elsewhere
// (eight would spill AVX's sixteen registers). The lanes are independent, so the
// bits do not depend on the width. Each width has its own inline namespace, so
// that a file built for the other width (tests/CMakeLists.txt: the four-lane
// test on an AVX-512 machine) cannot share an inline function with this one.
#if defined(__AVX512F__)
#define TERRON_LANE_WIDTH_NAMESPACE eight_lanes
#else
#define TERRON_LANE_WIDTH_NAMESPACE four_lanes
#endif
inline namespace TERRON_LANE_WIDTH_NAMESPACE {
#if defined(__AVX512F__)
constexpr int kLanes = 8;
#else
constexpr int kLanes = 4;
#endif
typedef double Lanes __attribute__((vector_size(8 * kLanes)));
typedef std::int64_t LaneMask __attribute__((vector_size(8 * kLanes)));  // -1: true, 0: false

// The square root of each lane, a native vector (AVX-512 or AVX) at a time.
inline Lanes lane_sqrt(Lanes a) {
#if defined(__AVX512F__) || defined(__AVX__)
#if defined(__AVX512F__)
  typedef __m512d Native;
  // The masked form with every lane set: GCC 12's _mm512_sqrt_pd reads an
  // undefined source and warns.
  auto native_sqrt = [](Native x) { return _mm512_mask_sqrt_pd(x, __mmask8(0xff), x); };
#else
  typedef __m256d Native;
  auto native_sqrt = [](Native x) { return _mm256_sqrt_pd(x); };
#endif
  constexpr int kPerNative = int(sizeof(Native) / sizeof(double));
  static_assert(kLanes % kPerNative == 0, "whole native vectors");
  Lanes r;
  for (int at = 0; at < kLanes; at += kPerNative) {
    Native x;
    __builtin_memcpy(&x, reinterpret_cast<const double*>(&a) + at, sizeof x);
    x = native_sqrt(x);
    __builtin_memcpy(reinterpret_cast<double*>(&r) + at, &x, sizeof x);
  }
  return r;
#else
  Lanes r;
  for (int l = 0; l < kLanes; ++l) r[l] = std::sqrt(a[l]);
  return r;
#endif
}

// rows[r][c] becomes rows[c][r]: log2(kLanes) butterfly stages, each swapping the
// off-diagonal blocks of width s between rows a and a + s (two-register shuffles,
// no memory). Gathers particle records into lanes (world/pair_kernels.cpp): one
// vector load a record and a transpose instead of a scalar load a field and lane.
template <int S, std::size_t... E>
inline void transpose_stage(Lanes* rows, std::index_sequence<E...>) {
  constexpr LaneMask lo = {std::int64_t((E & S) ? kLanes + E - S : E)...};
  constexpr LaneMask hi = {std::int64_t((E & S) ? kLanes + E : E + S)...};
  for (int a = 0; a < kLanes; ++a) {
    if (a & S) continue;
    const Lanes ra = rows[a], rb = rows[a + S];
    rows[a] = __builtin_shuffle(ra, rb, lo);
    rows[a + S] = __builtin_shuffle(ra, rb, hi);
  }
}
inline void transpose_lanes(Lanes* rows) {
  constexpr auto e = std::make_index_sequence<kLanes>{};
  transpose_stage<1>(rows, e);
  transpose_stage<2>(rows, e);
  if constexpr (kLanes > 4) transpose_stage<4>(rows, e);
  static_assert(kLanes == 4 || kLanes == 8, "a transpose of four or eight lanes");
}

// std::max(a, 0.0), its NaN and -0.0 included: (a < 0) ? 0 : a.
inline Lanes lane_max0(Lanes a) { return a < 0.0 ? Lanes{} : a; }

struct Lanes3 {
  Lanes x, y, z;
};
inline Lanes3 operator+(const Lanes3& a, const Lanes3& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Lanes3 operator-(const Lanes3& a, const Lanes3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Lanes3 operator*(Lanes s, const Lanes3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline Lanes3 operator*(const Lanes3& a, Lanes s) { return {a.x * s, a.y * s, a.z * s}; }
inline Lanes3 operator/(const Lanes3& a, Lanes s) { return {a.x / s, a.y / s, a.z / s}; }
inline Lanes dot(const Lanes3& a, const Lanes3& b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }
inline Lanes squared_norm(const Lanes3& a) { return (a.x * a.x + a.y * a.y) + a.z * a.z; }
inline Lanes3 cross(const Lanes3& a, const Lanes3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline Lanes3 select(LaneMask m, const Lanes3& a, const Lanes3& b) {
  return {m ? a.x : b.x, m ? a.y : b.y, m ? a.z : b.z};
}

// ContactInput and the pair constants the law reads, kLanes contacts at a time.
struct ContactLanes {
  Lanes3 n, vc;
  Lanes delta, spin_n, kn, m_eff, area;
  Lanes ks_ratio, beta_n, beta_s, tan_phi, cohesion, tensile;
};

// The history each contact carries: in on entry, out on return.
struct HistoryLanes {
  Lanes3 shear;
  Lanes delta0;
  LaneMask bonded;  // flags & kBonded
};

struct OutputLanes {
  Lanes3 force, torque_i_per_arm;
  Lanes fn_elastic;
  LaneMask interacting;  // evaluate_contact's return value
};

// evaluate_contact<D, history, C, none> on each lane whose `present` is set.
template <DampingModel D, CohesionModel C>
inline __attribute__((always_inline)) OutputLanes evaluate_contact_lanes(const ContactLanes& in,
                                                                         double dt,
                                                                         LaneMask present,
                                                                         HistoryLanes& h) {
  const LaneMask touching = in.delta > 0.0;
  LaneMask bonded = C == CohesionModel::bond ? h.bonded : LaneMask{};
  LaneMask live = present & (touching | bonded);
  const Lanes ks = in.ks_ratio * in.kn;
  const Lanes vn = dot(in.vc, in.n);
  Lanes fn_el = in.kn * (in.delta - (bonded ? h.delta0 : Lanes{}));
  if (C == CohesionModel::bond) {  // tensile failure
    const LaneMask torn = bonded & (-fn_el > in.tensile * in.area);
    bonded &= ~torn;
    live &= ~(torn & ~touching);
    fn_el = torn ? in.kn * in.delta : fn_el;
  }
  Lanes fn_damp{}, eta_s{};
  if (D == DampingModel::viscous) {
    fn_damp = 2.0 * in.beta_n * lane_sqrt(in.kn * in.m_eff) * vn;
    eta_s = 2.0 * in.beta_s * lane_sqrt(ks * in.m_eff);
  }
  const Lanes3 vt = in.vc - vn * in.n;
  // Rotate the stored spring into the current tangent plane, keeping |F_s|.
  Lanes3 shear = h.shear;
  const Lanes old2 = squared_norm(shear);
  Lanes3 s = shear - dot(shear, in.n) * in.n;
  s = s + (in.spin_n * dt) * cross(in.n, s);
  const Lanes new2 = squared_norm(s);
  const Lanes3 rotated = select(new2 > 0.0, s * lane_sqrt(old2 / new2), Lanes3{});
  shear = select(old2 > 0.0, rotated, shear);
  shear = shear - (ks * dt) * vt;
  Lanes3 ft = shear - eta_s * vt;
  Lanes cohesive{};
  if (C == CohesionModel::contact) cohesive = in.cohesion * in.area;
  if (C == CohesionModel::bond) cohesive = bonded ? in.cohesion * in.area : Lanes{};
  Lanes cap = (bonded ? fn_el : lane_max0(fn_el)) * in.tan_phi + cohesive;
  const Lanes ft2 = squared_norm(ft);
  const LaneMask over = (ft2 > cap * cap) | (cap < 0.0);
  if (C == CohesionModel::bond) {  // shear failure of the bond
    const LaneMask broken = over & bonded;
    bonded &= ~broken;
    const LaneMask lost = broken & ~touching;
    live &= ~lost;
    shear = select(lost, Lanes3{}, shear);
    fn_el = broken ? in.kn * in.delta : fn_el;
    cap = broken ? lane_max0(fn_el) * in.tan_phi : cap;
  }
  const LaneMask slide = over & (ft2 > cap * cap);
  ft = select(slide, ft * (cap / lane_sqrt(ft2)), ft);
  h.shear = select(slide, ft, shear);
  h.bonded = bonded;
  OutputLanes out;
  out.interacting = live;
  out.fn_elastic = fn_el;
  out.force = (-(fn_el + fn_damp)) * in.n + ft;
  out.torque_i_per_arm = cross(in.n, ft);
  return out;
}

}  // inline namespace TERRON_LANE_WIDTH_NAMESPACE
}  // namespace terron
