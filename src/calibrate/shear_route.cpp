#include "calibrate/shear_route.hpp"

#include "core/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace terron {

FrictionPlane fit_friction_plane(const std::vector<double>& x, const std::vector<double>& y,
                                 const std::vector<double>& z) {
  const std::size_t n = x.size();
  if (n < 4 || y.size() != n || z.size() != n)
    throw std::invalid_argument("fit_friction_plane: needs at least 4 points of equal count, got " +
                                std::to_string(n) + ", " + std::to_string(y.size()) + ", " +
                                std::to_string(z.size()));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || !std::isfinite(z[i]))
      throw std::invalid_argument("fit_friction_plane: a value is not finite");
  double mx = 0, my = 0, mz = 0;
  for (std::size_t i = 0; i < n; ++i) mx += x[i] / double(n), my += y[i] / double(n), mz += z[i] / double(n);
  // Centred normal equations: [sxx sxy; sxy syy] [b1 b2] = [sxz syz].
  double sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0, szz = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - mx, dy = y[i] - my, dz = z[i] - mz;
    sxx += dx * dx, sxy += dx * dy, syy += dy * dy, sxz += dx * dz, syz += dy * dz, szz += dz * dz;
  }
  const double det = sxx * syy - sxy * sxy;
  if (!(det > 1e-12 * sxx * syy))
    throw std::invalid_argument(
        "fit_friction_plane: the points do not span both micro-friction and micro-cohesion");
  FrictionPlane p;
  p.per_phi_mu = (sxz * syy - syz * sxy) / det;
  p.per_c_mu = (syz * sxx - sxz * sxy) / det;
  p.intercept = mz - p.per_phi_mu * mx - p.per_c_mu * my;
  p.n = n;
  double ssr = 0;
  for (std::size_t i = 0; i < n; ++i) {
    p.residuals.push_back(z[i] - p.eval(x[i], y[i]));
    ssr += p.residuals.back() * p.residuals.back();
  }
  p.r2 = szz > 0 ? 1.0 - ssr / szz : 1.0;
  return p;
}

double cohesion_of(const CalibrationRelations& rel, double phi_mu, double c_mu) {
  return rel.cohesion_intercept_pa + rel.slope_of_phimu.eval(phi_mu) * c_mu;
}

namespace {

struct Box {
  double f0, f1, c0, c1;
};


}  // namespace

ClosestInversion invert_closest(const FrictionPlane& plane, const CalibrationRelations& rel,
                                double target_phi, double target_c, double tol_phi, double tol_c,
                                bool allow_extrapolation, double phi_off, double c_off) {
  for (double v : {target_phi, target_c, tol_phi, tol_c, phi_off, c_off})
    if (!std::isfinite(v)) throw std::invalid_argument("invert_closest: a value is not finite");
  if (!(tol_phi > 0 && tol_c > 0))
    throw std::invalid_argument("invert_closest: the tolerances must be > 0");
  if (!(rel.phimu_min <= rel.phimu_max && rel.cmu_min <= rel.cmu_max))
    throw std::invalid_argument("invert_closest: the swept ranges are unset or reversed");
  Box box{rel.phimu_min, rel.phimu_max, rel.cmu_min, rel.cmu_max};
  if (allow_extrapolation) {  // the box widened by 1.5 of its size each way, kept >= 0
    const double df = 1.5 * (box.f1 - box.f0), dc = 1.5 * (box.c1 - box.c0);
    box = {std::max(0.0, box.f0 - df), box.f1 + df, std::max(0.0, box.c0 - dc), box.c1 + dc};
  }
  const double want_phi = target_phi - phi_off, want_c = target_c - c_off;
  auto miss = [&](double f, double c, double& mphi, double& mc) {
    mphi = (plane.eval(f, c) - want_phi) / tol_phi;
    mc = (cohesion_of(rel, f, c) - want_c) / tol_c;
    return mphi * mphi + mc * mc;
  };
  double best_f = box.f0, best_c = box.c0, best = HUGE_VAL, mphi = 0, mc = 0;
  constexpr int kSteps = 200;
  Box search = box;
  for (int round = 0; round < 3; ++round) {
    const double hf = (search.f1 - search.f0) / kSteps, hc = (search.c1 - search.c0) / kSteps;
    for (int i = 0; i <= kSteps; ++i)
      for (int k = 0; k <= kSteps; ++k) {
        const double f = search.f0 + i * hf, c = search.c0 + k * hc;
        const double m = miss(f, c, mphi, mc);
        if (m < best) best = m, best_f = f, best_c = c;
      }
    search = {std::max(box.f0, best_f - 2 * hf), std::min(box.f1, best_f + 2 * hf),
              std::max(box.c0, best_c - 2 * hc), std::min(box.c1, best_c + 2 * hc)};
  }
  ClosestInversion r;
  miss(best_f, best_c, mphi, mc);
  r.inversion.phi_mu_deg = best_f, r.inversion.c_mu_pa = best_c;
  r.inversion.extrapolated = best_f < rel.phimu_min || best_f > rel.phimu_max ||
                             best_c < rel.cmu_min || best_c > rel.cmu_max;
  r.phi_predicted_deg = plane.eval(best_f, best_c) + phi_off;
  r.c_predicted_pa = cohesion_of(rel, best_f, best_c) + c_off;
  r.miss_in_tolerances = std::max(std::abs(mphi), std::abs(mc));
  // Reachable: the relations give the target to a tenth of its tolerance
  // (below what a verification run can resolve; the Table 1 grid's edge at
  // phi_mu 0.1 deg gave a miss of 0.02).
  r.reachable = r.miss_in_tolerances <= 0.1;
  if (!r.reachable)
    r.note = "the relations cannot give phi " + number_text(target_phi) + " deg and c " +
             number_text(target_c) + " Pa together inside phi_mu " + number_text(box.f0) + "-" + number_text(box.f1) +
             " deg, c_mu " + number_text(box.c0) + "-" + number_text(box.c1) + " Pa; closest: phi " +
             number_text(r.phi_predicted_deg) + " deg, c " + number_text(r.c_predicted_pa) + " Pa at phi_mu " +
             number_text(best_f) + " deg, c_mu " + number_text(best_c) + " Pa";
  return r;
}

}  // namespace terron
