// Student's t quantile for 90 % intervals of a mean from a few independent
// values (specimens of a calibration, beds of a tillage pass).
#pragma once

namespace terron {

// The 95 % quantile of Student's t with `dof` degrees of freedom: the half
// width of a two-sided 90 % interval is t * se. Tabulated to 3 decimals for
// 1-30, interpolated in 1/dof beyond (1.645 in the limit); NaN for dof < 1.
double student_t_95(double dof);

}  // namespace terron
