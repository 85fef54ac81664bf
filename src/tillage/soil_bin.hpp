// The soil bin of a tillage scene: spheres seeded on a lattice over the bin,
// deposited under gravity until at rest, trimmed to the soil depth, brought to
// the wanted bulk density by scaling the grains' density (the packing is what
// deposition gives; the mass per volume is what the soil has), and bonded.
// Made once and saved; every pass with the same bin settings reuses it.
#pragma once
#include <string>

#include "tillage/tillage_file.hpp"
#include "world/world.hpp"

namespace terron {

struct SoilBinReport {
  std::size_t particles = 0, bonds = 0;
  double surface_z = 0;         // mean top of the soil [m]
  double porosity = 0;          // of the bin up to surface_z
  double particle_density = 0;  // kg/m^3 after the bulk-density scaling
  double bulk_density = 0;      // kg/m^3, achieved
  double settle_time = 0;       // s simulated
  bool reused = false;
};

// Material slots of a tillage world.
constexpr std::uint16_t kBinSoil = 0, kBinTool = 1, kBinSmooth = 2, kBinBase = 3;

// Walls: base, x_start, x_end, side_left, side_right.
World make_soil_bin(const TillageSpec& spec, SoilBinReport& report);
// make_soil_bin through a cache folder (empty: no cache).
World load_or_make_soil_bin(const TillageSpec& spec, const std::string& cache_dir,
                            SoilBinReport& report);
// The world's skeleton (materials, model, walls) before particles.
// The neighbour skin of a bin: bonded pairs must stay listed up to the bond distance.
double soil_bin_skin(const TillageSpec& t);
World soil_bin_skeleton(const TillageSpec& spec);

}  // namespace terron
