// The paper's virtual direct shear test: a split cylindrical box (lower half
// fixed, upper half moved sideways at constant speed), a top platen held at
// the normal pressure by a servo, the shear force read on the lower half.
#pragma once
#include <cstddef>
#include <vector>

#include "world/world.hpp"

namespace terron {

struct DirectShearSpec {
  double normal_pressure = 50e3;        // Pa, on the box's full area pi R^2
  double shear_velocity = 0.05;         // m/s (the paper's 1.3 mm/s is far too slow, docs/model.md)
  double shear_distance = 0.02;         // m
  double consolidation_max_time = 0.2;  // s, platen servo before shearing
  double servo_gain = 0.3;  // fraction of the force error closed per step (0.05 lagged 40 % low)
  double servo_integral_gain = 1e-4;  // per step on the summed error (removes the dilatancy lag)
  // A low limit clips the platen's retreat from force spikes but not its
  // approach after drops, which biased the mean force high (+5 % with 0.1 m/s).
  double servo_max_speed = 0.5;  // m/s
  double record_every = 2e-4;    // m of shear displacement between curve points
  // The peak is the largest mean of the curve over this much displacement (0:
  // the largest point). A small box's curve rattles by a third of its level
  // as single force chains form and buckle; its raw maximum is that rattle.
  double peak_window = 0.0;  // m
  bool progress = false;     // a progress line on stderr every 10 s
};

// The walls of the box, in the order run_direct_shear builds them.
namespace ShearBoxWall {
enum : std::size_t { base = 0, lower_box, upper_box, lower_flange, upper_flange, platen };
}

// One recorded point. Both stresses are on the same plane: the overlap of the
// two halves' circular sections at this displacement.
struct ShearPoint {
  double displacement = 0;   // m
  double shear_force = 0;    // N, on the lower half along the shear direction
  double normal_force = 0;   // N, on the platen
  double area = 0;           // m^2, overlap of the two halves' sections
  double shear_stress = 0;   // Pa, shear force / overlap area
  double normal_stress = 0;  // Pa, normal force / overlap area
  double platen_rise = 0;    // m, dilatancy (positive up) since the start of shear
};
// The point's stresses from its forces on a box of radius R.
ShearPoint shear_point(double displacement, double shear_force, double normal_force, double R,
                       double platen_rise);

struct DirectShearResult {
  std::vector<ShearPoint> curve;
  double peak_shear_stress = 0, displacement_at_peak = 0;
  // Pa, mean normal stress on the overlap area over the peak's window: the
  // envelope's abscissa (the applied force over the full section is
  // normal_stress_mean).
  double normal_stress_at_peak = 0;
  double residual_shear_stress = 0;  // mean over the last 20 % of the displacement
  double normal_stress_mean = 0;  // Pa, mean platen force over the full section pi R^2
  double normal_pressure_max_deviation = 0;  // max |N/(pi R^2) - target| / target during shear
  double inertial_number = 0;                // shear rate d sqrt(rho/p) (mean)
  double kinetic_to_elastic_max = 0;         // max KE / elastic energy during shear
  double wall_seconds = 0;
  double shear_wall_seconds = 0;  // of which the shear itself (after consolidation)
  std::int64_t consolidation_steps = 0, shear_steps = 0;
  double consolidation_seconds = 0;  // simulated time the servo took to reach the pressure
  std::size_t particles = 0;
  // Intact bonds at the start of consolidation, at the start of shear and at
  // the end (measured: consolidation to 30-90 kPa breaks at most 6 of ~1,500;
  // the shear breaks 20-40 %).
  std::size_t bonds_before_consolidation = 0, bonds_at_shear_start = 0, bonds_at_end = 0;
};

// The specimen must come from make_specimen (walls "base" and "mould" of the
// box's diameter, height = the box's). The mould becomes the two halves.
DirectShearResult run_direct_shear(World specimen, double box_diameter, double box_height,
                                   const DirectShearSpec& spec);
// The window of points first .. last - 1 whose mean of y is largest, the mean
// and the window's centre (peak_of_moving_mean's rule).
struct WindowPeak {
  double value = 0, centre = 0;
  std::size_t first = 0, last = 0;
};
WindowPeak peak_of_window_means(const std::vector<double>& x, const std::vector<double>& y,
                                double window);
// Mean of y over a window found by peak_of_window_means on the same points.
double mean_over(const std::vector<double>& y, const WindowPeak& window);
// The largest mean of y over a window of x (points x_i .. x_i + window, the
// window inside the curve), with the window's centre in `at`; window 0: the
// largest y. x ascending; throws when the curve is shorter than the window.
double peak_of_moving_mean(const std::vector<double>& x, const std::vector<double>& y,
                           double window, double* at = nullptr);
// Area common to two circles of radius R whose centres are d apart.
double circle_overlap_area(double R, double d);

}  // namespace terron
