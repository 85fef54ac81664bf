// Analytical reference draft of a tillage tool, printed beside the DEM result: McKyes' planar
// soil failure wedge for a wide blade (2-D) and the McKyes-Ali wedge-plus-crescents model for
// a narrow tine (3-D), with Rankine's and Coulomb's passive earth pressure as the classical
// limits the wedge must reproduce. Units: SI (N, m, Pa, N/m^3, m/s); angles in degrees in the
// API, radians inside.
//
// Sources: Reece (1965) "The fundamental equation of earth-moving mechanics", Proc. IMechE
// 179(3F) (the universal earthmoving equation form); McKyes (1985) "Soil Cutting and Tillage",
// Elsevier, ch. 4 (the wedge, its N factors, the inertial term, the narrow tool model);
// McKyes & Ali (1977) J. Terramechanics 14(2) (narrow tool); Rankine (1857); Coulomb (1776).
// No book was at hand while writing this: every formula below was derived here from the
// equilibrium stated, and checked against the printed forms as remembered (noted where unsure).
//
// Geometry (x = direction of travel, z up). The tool tip is at depth d. The blade face rises from
// the tip at the rake angle alpha from the horizontal (90 = vertical; < 90 leans back under the
// soil, as a lifting blade). The rupture plane rises from the tip at beta to the horizontal and
// meets the surface d cot(beta) ahead of the tip, i.e. r = d (cot alpha + cot beta) ahead of
// where the blade meets the surface. The wedge is the triangle between the two and the surface.
//
// Forces on the wedge, per unit width (the wedge moves up the rupture plane, and slides up the
// blade relative to the blade, since (v_wedge - v_tool).t_blade = v sin(beta)/sin(alpha+beta) > 0):
//   weight      W  = 1/2 gamma d^2 (cot alpha + cot beta)          downward
//   surcharge   Q  = q d (cot alpha + cot beta)                     downward
//   cohesion    C  = c d / sin(beta)      along the rupture plane, opposing the wedge (down-back)
//   adhesion    Ca = c_a d / sin(alpha)   along the blade, opposing the sliding (down the blade)
//   inertia     I  = (gamma/g) v^2 d sin(alpha)/sin(alpha+beta)   along the rupture plane like C:
//                    the soil at rest entering at the rate v d reaches the wedge speed
//                    v sin(alpha)/sin(alpha+beta) along the plane (momentum flux, McKyes 1985)
//   reaction    R  at phi from the rupture plane's normal, friction opposing the wedge
//   blade       P  at delta from the blade's normal, i.e. at (alpha + delta) from the vertical:
//                  P = P (sin(alpha+delta), cos(alpha+delta)) on the wedge
// Resolving perpendicular to R eliminates it:
//   P sin(alpha+delta+beta+phi) = (W + Q) sin(beta+phi) + (C + I) cos(phi) - Ca cos(alpha+beta+phi)
// hence Reece's form, with S = sin(alpha + delta + beta + phi):
//   P/w = gamma d^2 N_gamma + c d N_c + c_a d N_ca + q d N_q + (gamma v^2 / g) d N_a
//   N_gamma = (cot alpha + cot beta) sin(beta+phi) / (2 S)
//   N_c     = cos(phi) / (sin(beta) S)
//   N_ca    = -cos(alpha+beta+phi) / (sin(alpha) S)
//   N_q     = (cot alpha + cot beta) sin(beta+phi) / S               (= 2 N_gamma)
//   N_a     = sin(alpha) cos(phi) / (sin(alpha+beta) S)
// Dividing through by sin(beta+phi) gives McKyes' printed forms (a, b, p, dl = alpha, beta, phi,
// delta; D = cos(a+dl) + sin(a+dl) cot(b+p)):
//   N_gamma = (cot a + cot b) / (2 D),  N_c = [1 + cot b cot(b+p)] / D,
//   N_ca = [1 - cot a cot(b+p)] / D,    N_a = [tan b + cot(b+p)] / (D [1 + tan b cot a]).
// Forces on the tool (the reactions of the blade's forces on the wedge):
//   draft    H = P sin(alpha+delta) + Ca cos(alpha)       (opposes travel; reported positive)
//   vertical V = P cos(alpha+delta) - Ca sin(alpha)       (positive = soil pulls the tool DOWN)
// A raked blade (alpha+delta < 90) is pulled in; a rough vertical one lifted: V = -P sin(delta).
//
// Failure angle: the wedge that fails is the one needing the least force, so beta minimises the
// TOTAL P over beta in (0, min(90 deg, 180 deg - alpha - delta - phi)) (S -> 0 at the upper end),
// by a 2000-point scan refined by golden section. One beta serves all terms because the wedge is
// one mechanism; this is how McKyes (1985) uses Reece's equation. Minimising each N on its own
// would give each term its own wedge and a sum below any real wedge's force (not done here).
// H and V have the same minimiser as P (Ca does not depend on beta).
//
// Narrow tine (McKyes & Ali 1977): the centre wedge of the tine's width w plus two side crescents,
// each a circular sector at the surface of radius r = d (cot alpha + cot beta) centred where the
// tine face meets the surface, from the forward direction to the crescent angle rho' where the
// arc comes abreast of the tip:  cos(rho') = d cot(alpha) / r = cot(alpha)/(cot alpha + cot beta)
// (rho' = 90 deg for a vertical tine; recalled form, alpha <= 90 only). Each crescent is cut into
// radial slivers, each taken as a 2-D wedge with the centre's beta (the McKyes-Ali assumption);
// a sliver at angle theta carries weight gamma d r^2 dtheta / 6 (a pyramid of height d on the
// sector element), cohesion on r d dtheta / (2 sin beta) and surcharge on r^2 dtheta / 2, and
// acts in its own radial plane, so its forward share has a factor cos(theta). Integrating theta
// over (0, rho') on both sides gives (derived; agrees with the published form as remembered):
//   N_gamma = [r/(2d)] [1 + (2r/(3w)) sin rho'] sin(beta+phi) / S
//   N_c     = cos(phi) [1 + (r/w) sin rho'] / (sin(beta) S)
//   N_q     = (r/d) [1 + (r/w) sin rho'] sin(beta+phi) / S
//   N_ca    as the 2-D blade (the crescents do not touch the tool)
//   N_a     as the 2-D blade times [1 + (r/w) sin rho'] (assumed here: the inertial force is
//           spread over the rupture surface like cohesion; not from the paper)
// and P = w (gamma d^2 N_gamma + ...), beta again minimising P. As w/d grows the side terms fade
// and the tine tends to the 2-D blade per unit width.
//
// Classical limits (per unit width):
//   Rankine, smooth vertical wall:  K_p = tan^2(45 + phi/2),
//     P_p = 1/2 gamma d^2 K_p + 2 c d sqrt(K_p) + q d K_p  (the wedge gives exactly this at
//     alpha = 90, delta = c_a = 0: every term is minimised by beta = 45 - phi/2)
//   Coulomb, rough wall at rake alpha (theta = 90 - alpha from the vertical), level ground:
//     K_pc = cos^2(phi+theta) / (cos^2 theta cos(delta-theta)
//            [1 - sqrt(sin(phi+delta) sin(phi) / (cos(delta-theta) cos theta))]^2)
//     P = 1/2 gamma d^2 K_pc at delta from the wall normal, which is the cohesionless planar wedge;
//     theta = 0 gives cos^2 phi / (cos delta [1 - sqrt(sin(phi+delta) sin phi / cos delta)]^2).
//
// Allowed inputs (std::invalid_argument naming the quantity and the range otherwise):
// depth, width > 0; unit_weight, cohesion, adhesion, surcharge, travel_speed >= 0;
// friction_angle_deg in [0, 60); soil_metal_friction_deg in [0, 90); rake_angle_deg in (0, 180)
// ((0, 90] for the narrow tine); alpha + delta + phi < 180 (else no passive wedge exists).
#pragma once

namespace terron {

struct SoilProperties {
  double unit_weight = 0.0;              // gamma = rho g [N/m^3]
  double cohesion = 0.0;                 // c [Pa]
  double friction_angle_deg = 0.0;       // phi [deg]
  double adhesion = 0.0;                 // c_a, soil-metal [Pa]
  double soil_metal_friction_deg = 0.0;  // delta [deg]
  double surcharge = 0.0;                // q on the surface ahead of the tool [Pa]
};

struct BladeGeometry {
  double rake_angle_deg = 90.0;  // alpha from the horizontal, 90 = vertical [deg]
  double depth = 0.0;            // d, working depth of the tip [m]
  double width = 1.0;            // w [m]; the tine's width for narrow_tine_draft
};

struct WedgeResult {
  double draft = 0.0;              // H, horizontal force on the tool against travel [N]
  double vertical = 0.0;           // V [N], positive = downward on the tool (suction into soil)
  double force_total = 0.0;        // P = w (gamma d^2 N_gamma + ...), soil-face resultant [N]
                                   // excluding adhesion; at delta from the face normal
  double failure_angle_deg = 0.0;  // beta minimising P [deg]
  double N_gamma = 0.0;            // dimensionless factors at that beta (side terms included
  double N_c = 0.0;                // for the narrow tine)
  double N_ca = 0.0;
  double N_q = 0.0;
  double N_a = 0.0;                 // multiplies (gamma v^2 / g) d, g = 9.81 m/s^2
  double rupture_distance = 0.0;    // r = d (cot alpha + cot beta), ahead of the tool's top [m]
  double crescent_angle_deg = 0.0;  // rho' of the side crescents; 0 for the wide blade [deg]
};

// McKyes' 2-D wedge for a blade of width blade.width (forces in N for the whole width).
WedgeResult wide_blade_draft(const SoilProperties& soil, const BladeGeometry& blade,
                             double travel_speed = 0.0);

// McKyes & Ali's narrow tool: centre wedge of width tine.width plus two side crescents.
WedgeResult narrow_tine_draft(const SoilProperties& soil, const BladeGeometry& tine,
                              double travel_speed = 0.0);

// Rankine's passive coefficient tan^2(45 + phi/2).
double rankine_passive_coefficient(double friction_angle_deg);

// Rankine's passive force per unit width on a smooth vertical wall of height depth [N/m]:
// 1/2 gamma d^2 K_p + 2 c d sqrt(K_p) + q d K_p (adhesion and wall friction are ignored).
double rankine_passive_force_per_width(const SoilProperties& soil, double depth);

// Coulomb's passive coefficient for a wall with friction delta at rake angle alpha (90 =
// vertical) and level ground; P = 1/2 gamma d^2 K_pc, inclined at delta to the wall normal.
double coulomb_passive_coefficient(double friction_angle_deg, double wall_friction_deg,
                                   double rake_angle_deg = 90.0);

}  // namespace terron
