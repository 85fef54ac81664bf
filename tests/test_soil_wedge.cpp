// McKyes' soil failure wedge against closed forms (Rankine, Coulomb), against a brute-force
// vector equilibrium written out here independently of the N factors, and for monotonicity,
// the narrow tine's side crescents and input checks. Hand working in the comments.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tillage/soil_wedge.hpp"

using namespace terron;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;

BladeGeometry blade(double rake_deg, double depth, double width = 1.0) {
  BladeGeometry b;
  b.rake_angle_deg = rake_deg;
  b.depth = depth;
  b.width = width;
  return b;
}

// The Table 1 soil: dry density 1.18 g/cm^3 at 21.3 % moisture -> wet 1180 * 1.213 = 1431.34
// kg/m^3, gamma = 1431.34 * 9.81 = 14041.45 N/m^3.
SoilProperties table1_soil() {
  SoilProperties s;
  s.unit_weight = 1180.0 * 1.213 * 9.81;
  s.cohesion = 72.6e3;
  s.friction_angle_deg = 22.2;
  s.adhesion = 5.42e3;
  s.soil_metal_friction_deg = 15.3;
  return s;
}

using V2 = std::array<double, 2>;  // (x forward, z up)

struct Brute {
  double p = 1e300, beta = 0, draft = 0, vertical_down = 0;
};

// Brute force: for 1e5 failure angles, build the wedge from its three corners and solve the 2x2
// force balance e_R R + e_P P = -(W + C + Ca + I) for the magnitudes R and P by Cramer's rule.
Brute brute_force_wedge(const SoilProperties& s, double alpha_deg, double d, double v) {
  const double a = alpha_deg * kRad, phi = s.friction_angle_deg * kRad;
  const double del = s.soil_metal_friction_deg * kRad, rho = s.unit_weight / 9.81;
  const double beta_max = std::fmin(kPi / 2, kPi - a - del - phi);
  Brute best;
  const int n = 100000;
  for (int i = 1; i < n; ++i) {
    const double b = beta_max * i / n;
    const V2 tip{0, 0}, top{-d / std::tan(a), d}, crack{d / std::tan(b), d};
    const double area = 0.5 * std::fabs((top[0] - tip[0]) * (crack[1] - tip[1]) -
                                        (crack[0] - tip[0]) * (top[1] - tip[1]));
    const double len_r = std::hypot(crack[0], crack[1]), len_b = std::hypot(top[0], top[1]);
    const V2 tr{crack[0] / len_r, crack[1] / len_r};  // up the rupture plane
    const V2 tb{top[0] / len_b, top[1] / len_b};      // up the blade face
    const V2 nr{-tr[1], tr[0]};                       // rupture plane normal, into the wedge
    const V2 nb{tb[1], -tb[0]};                       // blade normal, into the wedge
    // The wedge slides up both surfaces, so friction points down them.
    const V2 er{std::cos(phi) * nr[0] - std::sin(phi) * tr[0],
                std::cos(phi) * nr[1] - std::sin(phi) * tr[1]};
    const V2 ep{std::cos(del) * nb[0] - std::sin(del) * tb[0],
                std::cos(del) * nb[1] - std::sin(del) * tb[1]};
    // Wedge speed along tr from contact with the blade moving at (v, 0): (s tr - v x).nb = 0;
    // soil enters at the rate v d and is accelerated to it: inertial load -rho v d s tr.
    const double speed = v * nb[0] / (tr[0] * nb[0] + tr[1] * nb[1]);
    const double inertia = rho * v * d * speed;
    const V2 ca{-s.adhesion * len_b * tb[0], -s.adhesion * len_b * tb[1]};
    const V2 known{-s.cohesion * len_r * tr[0] - inertia * tr[0] + ca[0],
                   -s.unit_weight * area - s.cohesion * len_r * tr[1] - inertia * tr[1] + ca[1]};
    const V2 rhs{-known[0], -known[1]};
    const double det = er[0] * ep[1] - ep[0] * er[1];
    const double p = (er[0] * rhs[1] - rhs[0] * er[1]) / det;
    if (p < best.p) {
      best.p = p;
      best.beta = b / kRad;
      best.draft = p * ep[0] + ca[0];          // blade's push on the wedge, forward
      best.vertical_down = p * ep[1] + ca[1];  // blade's push on the wedge, up = tool pushed down
    }
  }
  return best;
}

}  // namespace

TEST(SoilWedge, SmoothVerticalCohesionlessIsRankine) {
  // alpha = 90, delta = c_a = 0: N_gamma = cot(b) tan(b+phi)/2, least at b = 45 - phi/2 with
  // tan(45+phi/2)/tan(45-phi/2) = K_p. phi = 30: K_p = tan^2 60 = 3, gamma = 18 kN/m^3,
  // d = 0.2 m: P = 0.5 * 18000 * 0.04 * 3 = 1080 N per metre.
  for (double phi : {0.0, 10.0, 20.0, 30.0, 45.0}) {
    SoilProperties s;
    s.unit_weight = 18e3;
    s.friction_angle_deg = phi;
    const WedgeResult r = wide_blade_draft(s, blade(90, 0.2));
    const double kp = rankine_passive_coefficient(phi);
    EXPECT_NEAR(r.draft, 0.5 * 18e3 * 0.04 * kp, 1e-6 * r.draft) << "phi " << phi;
    EXPECT_NEAR(r.force_total, r.draft, 1e-9 * r.draft);
    EXPECT_NEAR(r.vertical, 0.0, 1e-9 * r.draft);  // smooth vertical wall: purely horizontal
    if (phi > 0) {  // phi = 0, c = 0: N_gamma = 1/2 for every beta, no unique failure angle
      EXPECT_NEAR(r.failure_angle_deg, 45 - phi / 2, 0.01) << "phi " << phi;
    }
  }
  EXPECT_NEAR(rankine_passive_coefficient(30), 3.0, 1e-12);
  SoilProperties s30;
  s30.unit_weight = 18e3;
  s30.friction_angle_deg = 30;
  EXPECT_NEAR(wide_blade_draft(s30, blade(90, 0.2)).draft, 1080.0, 1080e-6);
}

TEST(SoilWedge, SmoothVerticalWithCohesionAndSurchargeIsRankine) {
  // N_c = cos(phi)/(sin b cos(b+phi)) = 2 cos(phi)/(sin(2b+phi) - sin(phi)) is least at
  // 2b + phi = 90, the same b = 45 - phi/2 as N_gamma (and N_q = 2 N_gamma), so minimising the
  // sum gives Rankine exactly: 2 cos(phi)/(1 - sin(phi)) = 2 sqrt(K_p).
  // phi = 30, c = 10 kPa, d = 0.2: 2 * 1e4 * 0.2 * sqrt(3) = 6928.203 N; + 1080 = 8008.203 N.
  // With q = 5 kPa: + q d K_p = 5000 * 0.2 * 3 = 3000 N -> 11008.203 N.
  SoilProperties s;
  s.unit_weight = 18e3;
  s.cohesion = 10e3;
  s.friction_angle_deg = 30;
  WedgeResult r = wide_blade_draft(s, blade(90, 0.2));
  EXPECT_NEAR(r.draft, 8008.2032, 1e-4);
  EXPECT_NEAR(r.draft, rankine_passive_force_per_width(s, 0.2), 1e-6 * r.draft);
  EXPECT_NEAR(r.failure_angle_deg, 30.0, 0.01);
  EXPECT_NEAR(r.N_c, 2 * std::sqrt(3.0), 1e-6);
  s.surcharge = 5e3;
  r = wide_blade_draft(s, blade(90, 0.2));
  EXPECT_NEAR(r.draft, 11008.2032, 1e-4);
  EXPECT_NEAR(r.draft, rankine_passive_force_per_width(s, 0.2), 1e-6 * r.draft);
}

TEST(SoilWedge, RoughWallCohesionlessIsCoulomb) {
  // phi = 30, delta = 20, vertical: cos^2 30 = 0.75; sin 50 sin 30 / cos 20 = 0.383022/0.939693
  // = 0.407604, sqrt = 0.638439, (1 - 0.638439)^2 cos 20 = 0.130727 * 0.939693 = 0.122843,
  // K_pc = 0.75 / 0.122843 = 6.1054; P = 0.5 * 18000 * 0.04 * 6.1054 = 2197.9 N at 20 deg.
  SoilProperties s;
  s.unit_weight = 18e3;
  s.friction_angle_deg = 30;
  s.soil_metal_friction_deg = 20;
  const double kpc = coulomb_passive_coefficient(30, 20);
  EXPECT_NEAR(kpc, 6.1054, 1e-4);
  WedgeResult r = wide_blade_draft(s, blade(90, 0.2));
  EXPECT_NEAR(r.force_total, 0.5 * 18e3 * 0.04 * kpc, 1e-6 * r.force_total);
  EXPECT_NEAR(r.draft, r.force_total * std::cos(20 * kRad), 1e-9 * r.draft);
  // The soil rises along the vertical face, so its friction lifts the tool: V = -P sin 20.
  EXPECT_NEAR(r.vertical, -r.force_total * std::sin(20 * kRad), 1e-9 * r.draft);
  // Inclined walls: the planar wedge is still exactly Coulomb (theta = 90 - alpha).
  for (double alpha : {45.0, 60.0, 100.0}) {
    r = wide_blade_draft(s, blade(alpha, 0.2));
    const double k = coulomb_passive_coefficient(30, 20, alpha);
    EXPECT_NEAR(r.force_total, 0.5 * 18e3 * 0.04 * k, 1e-6 * r.force_total) << alpha;
  }
}

TEST(SoilWedge, FrictionlessCohesiveIsTwoCD) {
  // phi = 0, K_p = 1: N_c = 1/(sin b cos b) = 2/sin 2b, least (= 2) at b = 45.
  // c = 20 kPa, d = 0.15 m: P = 2 * 2e4 * 0.15 = 6000 N per metre.
  SoilProperties s;
  s.cohesion = 20e3;
  const WedgeResult r = wide_blade_draft(s, blade(90, 0.15));
  EXPECT_NEAR(r.draft, 6000.0, 6000e-6);
  EXPECT_NEAR(r.failure_angle_deg, 45.0, 0.01);
  EXPECT_NEAR(r.rupture_distance, 0.15, 1e-6);  // cot 90 + cot 45 = 1
}

TEST(SoilWedge, RakeBlade45TableSoilMatchesBruteForceEquilibrium) {
  // Hand working at the minimum found, beta = 47.010 deg (S = sin(45+15.3+47.01+22.2) = 0.77151):
  //   N_gamma = (1 + cot 47.01) sin 69.21 / (2 S) = 1.17067  -> 14041.45 * 0.01 * 1.17067 = 164.4
  //   N_c = cos 22.2 / (sin 47.01 S) = 1.64062                -> 72600 * 0.1 * 1.64062 = 11910.9
  //   N_ca = -cos 114.21 / (sin 45 S) = 0.75170               -> 5420 * 0.1 * 0.75170 = 407.4
  //   P = 12482.7 N; Ca = 5420 * 0.1 / sin 45 = 766.50 N;
  //   H = P sin 60.3 + Ca cos 45 = 11384.9 N, V = P cos 60.3 - Ca sin 45 = 5642.7 N (down).
  const SoilProperties s = table1_soil();
  const WedgeResult r = wide_blade_draft(s, blade(45, 0.1, 1.0));
  const Brute b = brute_force_wedge(s, 45, 0.1, 0.0);
  EXPECT_NEAR(r.force_total, b.p, 1e-4 * b.p);
  EXPECT_NEAR(r.draft, b.draft, 1e-4 * b.draft);
  EXPECT_NEAR(r.vertical, b.vertical_down, 1e-4 * b.vertical_down);
  EXPECT_NEAR(r.failure_angle_deg, b.beta, 0.01);
  EXPECT_NEAR(r.draft, 11384.9, 0.1);
  EXPECT_NEAR(r.vertical, 5642.7, 0.1);
  EXPECT_NEAR(r.failure_angle_deg, 47.01, 0.01);
  EXPECT_NEAR(r.rupture_distance, 0.1 * (1 + 1 / std::tan(r.failure_angle_deg * kRad)), 1e-12);
  EXPECT_NEAR(r.N_gamma, 1.17067, 1e-5);
  EXPECT_NEAR(r.N_c, 1.64062, 1e-5);
  EXPECT_NEAR(r.N_ca, 0.75170, 1e-5);
  // At 2 m/s the momentum flux adds rho v^2 d N_a = 1431.3 * 4 * 0.1 * N_a (about 480 N).
  const WedgeResult fast = wide_blade_draft(s, blade(45, 0.1, 1.0), 2.0);
  const Brute bf = brute_force_wedge(s, 45, 0.1, 2.0);
  EXPECT_NEAR(fast.force_total, bf.p, 1e-4 * bf.p);
  EXPECT_NEAR(fast.draft, bf.draft, 1e-4 * bf.draft);
  EXPECT_GT(fast.draft, r.draft);
}

TEST(SoilWedge, DraftGrowsWithDepthCohesionAndRake) {
  const SoilProperties s = table1_soil();
  double last = 0;
  for (double d : {0.05, 0.1, 0.15, 0.2}) {
    const double h = wide_blade_draft(s, blade(45, d)).draft;
    EXPECT_GT(h, last) << "depth " << d;
    last = h;
  }
  last = 0;
  for (double c : {0.0, 20e3, 72.6e3, 100e3}) {
    SoilProperties sc = s;
    sc.cohesion = c;
    const double h = wide_blade_draft(sc, blade(45, 0.1)).draft;
    EXPECT_GT(h, last) << "cohesion " << c;
    last = h;
  }
  // A steeper blade lifts less and pushes more: 45 -> 90 deg, d = 0.1 m, Table 1 soil
  // (values from an independent 20,000-point scan of the same N factors in Python).
  const double expected[] = {11384.88, 15919.58, 22757.96, 34250.67};
  last = 0;
  int i = 0;
  for (double alpha : {45.0, 60.0, 75.0, 90.0}) {
    const double h = wide_blade_draft(s, blade(alpha, 0.1)).draft;
    EXPECT_GT(h, last) << "rake " << alpha;
    EXPECT_NEAR(h, expected[i++], 0.02) << "rake " << alpha;
    last = h;
  }
}

TEST(SoilWedge, NarrowTineAddsSideCrescentsAndTendsToBladeWhenWide) {
  const SoilProperties s = table1_soil();
  const double d = 0.1;
  for (double w_over_d : {0.5, 1.0, 2.0, 10.0}) {
    const double w = w_over_d * d;
    const WedgeResult wide = wide_blade_draft(s, blade(45, d, w));
    const WedgeResult tine = narrow_tine_draft(s, blade(45, d, w));
    EXPECT_GT(tine.draft, wide.draft) << "w/d " << w_over_d;
    // rho' = acos(cot 45 / (cot 45 + cot beta)) at the tine's own beta.
    const double cot_b = 1 / std::tan(tine.failure_angle_deg * kRad);
    EXPECT_NEAR(tine.crescent_angle_deg, std::acos(1 / (1 + cot_b)) / kRad, 1e-9);
  }
  // w/d = 0.5 (Python scan of the same factors): P = 2238.79 N at beta = 63.51 deg against
  // P = 624.1 N (H = 569.2 N) for 0.05 m of wide blade: side terms dominate.
  // H = P sin 60.3 + Ca cos 45 with Ca = 5420 * 0.1 * 0.05 / sin 45 = 38.33 N -> 1971.78 N.
  const WedgeResult narrow = narrow_tine_draft(s, blade(45, d, 0.05));
  EXPECT_NEAR(narrow.force_total, 2238.79, 0.05);
  EXPECT_NEAR(narrow.draft, 1971.78, 0.05);
  EXPECT_NEAR(narrow.failure_angle_deg, 63.51, 0.01);
  // Side terms scale as r/w: at w/d = 200 (r ~ 0.19 m, w = 20 m) they add about 0.8 %.
  const double w = 200 * d;
  const double ratio =
      narrow_tine_draft(s, blade(45, d, w)).draft / wide_blade_draft(s, blade(45, d, w)).draft;
  EXPECT_GT(ratio, 1.0);
  EXPECT_LT(ratio, 1.05);
  // Vertical tine: the crescent is a full quarter circle on each side.
  EXPECT_NEAR(narrow_tine_draft(s, blade(90, d, 0.02)).crescent_angle_deg, 90.0, 1e-9);
}

namespace {
void expect_refused(const SoilProperties& s, const BladeGeometry& b, const std::string& name,
                    const std::string& range, bool narrow = false) {
  try {
    narrow ? narrow_tine_draft(s, b) : wide_blade_draft(s, b);
    ADD_FAILURE() << "accepted " << name;
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(name), std::string::npos) << m;
    EXPECT_NE(m.find(range), std::string::npos) << m;
  }
}
}  // namespace

TEST(SoilWedge, BadInputIsRefusedWithQuantityAndRange) {
  const SoilProperties s = table1_soil();
  expect_refused(s, blade(45, 0.0), "depth", "(0, inf)");
  expect_refused(s, blade(45, -0.1), "depth", "(0, inf)");
  expect_refused(s, blade(45, std::nan("")), "depth", "(0, inf)");
  expect_refused(s, blade(45, 0.1, 0.0), "width", "(0, inf)");
  for (double phi : {-1.0, 60.0, 75.0}) {
    SoilProperties bad = s;
    bad.friction_angle_deg = phi;
    expect_refused(bad, blade(45, 0.1), "friction_angle_deg", "[0, 60)");
  }
  expect_refused(s, blade(0, 0.1), "rake_angle_deg", "(0, 180)");
  expect_refused(s, blade(180, 0.1), "rake_angle_deg", "(0, 180)");
  expect_refused(s, blade(-5, 0.1), "rake_angle_deg", "(0, 180)");
  expect_refused(s, blade(120, 0.1), "rake_angle_deg", "(0, 90]", true);
  SoilProperties neg = s;
  neg.cohesion = -1;
  expect_refused(neg, blade(45, 0.1), "cohesion", "[0, inf)");
  // 150 + 15.3 + 22.2 >= 180: no passive wedge.
  expect_refused(s, blade(150, 0.1), "rake_angle_deg + soil_metal_friction_deg", "(0, 180)");
  EXPECT_THROW(rankine_passive_coefficient(60), std::invalid_argument);
  EXPECT_THROW(coulomb_passive_coefficient(30, 20, 0), std::invalid_argument);
}
