// Loading-rate study of the virtual lab tests (issue 4): one specimen, the same
// test at several loading rates, and per rate the peak, the wall time, the
// inertial number and the ratio of kinetic to elastic energy. The fastest
// rate whose peak stays within a tolerance of the slowest rate's is the one a
// default may use.
//
//   bench_lab_rate shear DIAMETER HEIGHT PRESSURE RATES... [--gain G] [--igain I]
//   bench_lab_rate compression DIAMETER HEIGHT COHESION RATES...
//
// DIAMETER, HEIGHT in m; PRESSURE and COHESION in Pa; RATES in m/s (shear: the
// upper box; compression: the platen). The soil is the calibration's: Table 1
// E and nu, phi_mu 6.4 deg, c_mu = t = COHESION (shear: no bonds), radii
// 1.0-1.5 mm (shear) or 1.5-2.0 mm (compression), seed 1.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "lab/compression.hpp"
#include "lab/direct_shear.hpp"
#include "lab/specimen.hpp"

using namespace terron;

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr,
                 "usage: bench_lab_rate shear|compression DIAMETER HEIGHT PRESSURE|COHESION "
                 "RATES... [--gain G] [--igain I] [--distance M] [--strain S]\n");
    return 2;
  }
  const std::string mode = argv[1];
  const double D = std::atof(argv[2]), H = std::atof(argv[3]), load = std::atof(argv[4]);
  std::vector<double> rates;
  double gain = 0.3, igain = 1e-4, vmax = 0.5, distance = 0.02, strain = 0.2;
  bool print_curve = false;
  double phimu = 6.4, wallmu = 15.3;
  for (int a = 5; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--gain") && a + 1 < argc)
      gain = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--igain") && a + 1 < argc)
      igain = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--distance") && a + 1 < argc)
      distance = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--strain") && a + 1 < argc)
      strain = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--curve"))
      print_curve = true;
    else if (!std::strcmp(argv[a], "--phimu") && a + 1 < argc)
      phimu = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--wallmu") && a + 1 < argc)
      wallmu = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--vmax") && a + 1 < argc)
      vmax = std::atof(argv[++a]);
    else
      rates.push_back(std::atof(argv[a]));
  }
  const bool shear = mode == "shear";
  SpecimenSpec s;
  s.diameter = D;
  s.height = H;
  // Both as the calibration's specimens (scenarios/calibration_table1.toml).
  s.radius_min = 1.0e-3;
  s.radius_max = 1.5e-3;
  s.soil.name = "soil";
  s.soil.density = 2650;
  s.soil.youngs_modulus = 53.9e6;
  s.soil.poisson_ratio = 0.28;
  s.soil.friction_angle_deg = phimu;
  s.soil.cohesion = shear ? 0.0 : load;
  s.soil.tensile_strength = shear ? 0.0 : load;
  s.soil.damping_normal = 0.3;
  s.soil.damping_tangential = 0.3;
  s.wall.name = "steel";
  s.wall.density = 7850;
  s.wall.youngs_modulus = 210e9;
  s.wall.poisson_ratio = 0.3;
  s.wall.friction_angle_deg = wallmu;
  s.model.cohesion = shear ? CohesionModel::none : CohesionModel::bond;
  s.local_damping = 0.4;
  const auto t0 = std::chrono::steady_clock::now();
  SpecimenReport rep;
  const World specimen = make_specimen(s, rep);
  const double t_spec =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("# %s, %.0f x %.0f mm, %zu particles, porosity %.3f, %d threads, specimen %.1f s\n",
              mode.c_str(), D * 1e3, H * 1e3, rep.particles, rep.porosity, omp_get_max_threads(),
              t_spec);
  if (shear) {
    std::printf("# normal pressure %.0f Pa, servo gain %g, integral gain %g, %.1f mm of shear\n",
                load, gain, igain, distance * 1e3);
    std::printf("%10s %12s %12s %12s %10s %10s %10s %9s\n", "v_m_s", "peak_Pa", "resid_Pa",
                "sigma_mean", "max_dev", "inertial", "KE/elast", "wall_s");
    for (double v : rates) {
      DirectShearSpec ds;
      ds.normal_pressure = v < 0 ? 90e3 : load;  // a negative rate: the same at 90 kPa
      v = std::abs(v);
      ds.shear_velocity = v;
      ds.shear_distance = distance;
      ds.servo_gain = gain;
      ds.servo_integral_gain = igain;
      ds.servo_max_speed = vmax;
      const DirectShearResult r = run_direct_shear(specimen, D, H, ds);
      std::printf("%10.4f %12.1f %12.1f %12.1f %10.4f %10.2e %10.2e %9.1f  consol %.4f s\n", v,
                  r.peak_shear_stress, r.residual_shear_stress, r.normal_stress_mean,
                  r.normal_pressure_max_deviation, r.inertial_number, r.kinetic_to_elastic_max,
                  r.wall_seconds, r.consolidation_seconds);
      if (print_curve)
        for (const auto& p : r.curve)
          std::printf("#   %8.5f %10.1f %10.1f %10.3e\n", p.displacement, p.shear_stress,
                      p.normal_stress * p.area / (M_PI * 0.25 * D * D), p.platen_rise);
      std::fflush(stdout);
    }
  } else {
    std::printf("# micro-cohesion = tensile strength %.0f Pa, to strain %.2f\n", load, strain);
    std::printf("%10s %12s %12s %12s %10s %10s %9s\n", "v_m_s", "ucs_Pa", "strain_pk", "E_Pa",
                "inertial", "KE/elast", "wall_s");
    for (double v : rates) {
      CompressionSpec cs;
      cs.platen_velocity = v;
      cs.final_strain = strain;
      // To the end: at slow rates the platen's seating gives an early small
      // peak that a stop rule would take for the failure.
      cs.stop_below_fraction_of_peak = 0.0;
      const CompressionResult r = run_unconfined_compression(specimen, D, cs);
      std::printf("%10.4f %12.1f %12.4f %12.3e %10.2e %10.2e %9.1f\n", v, r.ucs, r.strain_at_peak,
                  r.youngs_modulus, r.inertial_number, r.kinetic_to_elastic_max, r.wall_seconds);
      std::fflush(stdout);
    }
  }
  return 0;
}
