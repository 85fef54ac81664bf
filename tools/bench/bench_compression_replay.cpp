// bench_compression_replay: the unconfined compression of one specimen a
// calibration cached (DIR/specimens/specimen-<hash>.h5), at given micro
// parameters, printed with the bonds intact at every recorded point: the data
// behind the UCS rule (BENCHMARKS.md, "The UCS is the specimen's failure";
// tools/bench/ucs_failure/). The settings are the shipped calibration files'
// (contacts' density 2650 kg/m^3, nu 0.28, damping 0.3; frictionless steel
// platens; 0.02 m/s; a time step of 0.2 of the critical), so a case of such a
// calibration is reproduced to the last digit.
//
//   bench_compression_replay SPECIMEN.h5 PHI_MU_DEG C_MU_PA T_PA [E_PA [FINAL_STRAIN]]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "io/checkpoint.hpp"
#include "lab/compression.hpp"

using namespace terron;

namespace {

double number(const char* text, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end || !std::isfinite(v)) {
    std::fprintf(stderr, "bench_compression_replay: %s is '%s', expected a number\n", what, text);
    std::exit(2);
  }
  return v;
}

// The hash the cache names the file by, which load_checkpoint checks.
std::uint64_t hash_in_name(const std::string& path) {
  const std::size_t at = path.rfind("specimen-");
  if (at == std::string::npos || path.size() < at + 9 + 16) {
    std::fprintf(stderr, "bench_compression_replay: %s is not a cached specimen-<hash>.h5\n",
                 path.c_str());
    std::exit(2);
  }
  return std::strtoull(path.substr(at + 9, 16).c_str(), nullptr, 16);
}

World load_specimen(const std::string& path) {
  World w;
  Material soil, steel;
  soil.name = "soil", soil.density = 2650, soil.poisson_ratio = 0.28;
  soil.damping_normal = soil.damping_tangential = 0.3;
  soil.cohesion = soil.tensile_strength = 1;  // bonded; each run sets its strengths
  steel.name = "smooth_steel", steel.density = 7850, steel.youngs_modulus = 210e9;
  steel.poisson_ratio = 0.3, steel.friction_angle_deg = 0;
  w.materials = {soil, steel};
  w.model.cohesion = CohesionModel::bond;
  Wall base, mould;
  base.name = "base", mould.name = "mould", mould.shape = WallShape::cylinder;
  w.walls = {base, mould};
  w.prepare();
  RunState rs;
  load_checkpoint(path, w, rs, hash_in_name(path));
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5 || argc > 7) {
    std::fprintf(stderr,
                 "usage: bench_compression_replay SPECIMEN.h5 PHI_MU_DEG C_MU_PA T_PA [E_PA "
                 "[FINAL_STRAIN]]\n");
    return 2;
  }
  try {
    World w = load_specimen(argv[1]);
    Material& soil = w.materials[0];
    soil.friction_angle_deg = number(argv[2], "PHI_MU_DEG");
    soil.cohesion = number(argv[3], "C_MU_PA");
    soil.tensile_strength = number(argv[4], "T_PA");
    soil.youngs_modulus = argc > 5 ? number(argv[5], "E_PA") : 53.9e6;
    w.prepare();
    w.dt = std::min(w.dt, 0.2 * w.critical_time_step());
    CompressionSpec cs;
    cs.platen_velocity = 0.02;
    cs.final_strain = argc > 6 ? number(argv[6], "FINAL_STRAIN") : 0.015;
    const std::size_t bonds = w.bond_count();
    const double floor = failure_floor(w, M_PI * 0.010 * 0.010);
    const CompressionResult r = run_unconfined_compression(w, 0.020, cs);
    std::printf(
        "# %zu particles, %zu bonds; UCS %.1f Pa at strain %.5f, passed %d, E %.4g Pa, floor "
        "%.1f Pa\n",
        r.particles, bonds, r.ucs, r.strain_at_peak, int(r.peak_passed), r.youngs_modulus, floor);
    std::printf("strain,axial_stress_Pa,bonds_intact\n");
    for (const auto& p : r.curve) std::printf("%.6g,%.6g,%zu\n", p.strain, p.stress, p.bonds);
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      std::fprintf(stderr, "bench_compression_replay: writing the curve failed\n");
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_compression_replay: %s\n", e.what());
    return 1;
  }
  return 0;
}
