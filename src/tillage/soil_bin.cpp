#include "tillage/soil_bin.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "io/checked_file.hpp"
#include "io/checkpoint.hpp"
#include "io/scenario.hpp"
#include "lab/specimen.hpp"
#include "world/run_state.hpp"
#include "run/runner.hpp"
#include "run/setup.hpp"

namespace fs = std::filesystem;

namespace terron {

namespace {

Wall plane(const char* name, const Vec3& origin, const Vec3& normal, std::uint16_t material) {
  Wall w;
  w.name = name;
  w.origin = origin;
  w.normal = normal;
  w.material = material;
  return w;
}

std::uint64_t bin_hash(const TillageSpec& t) {
  std::ostringstream os;
  os.precision(17);
  const Material& m = t.soil.particles;
  os << "terron soil bin 1\n"
     << t.seed << ' ' << t.bin_length << ' ' << t.bin_width << ' ' << t.soil_depth << ' '
     << t.frictionless_sides << ' ' << t.settle_kinetic_ratio << ' ' << t.local_damping << ' '
     << t.safety_factor << '\n'
     << t.soil.radius_min << ' ' << t.soil.radius_max << ' ' << t.soil.bulk_density << '\n'
     << m.density << ' ' << m.youngs_modulus << ' ' << m.poisson_ratio
     << ' '
     // Strengths act only through bonds formed at the end: passes at other
     // strengths share the bin (bonded or not is what matters).
     << m.friction_angle_deg << ' ' << (m.tensile_strength > 0) << ' ' << m.damping_normal << ' '
     << m.damping_tangential << ' ' << m.rolling_friction << '\n'
     << int(t.model.normal) << ' ' << int(t.model.damping) << ' ' << int(t.model.tangential) << ' '
     << int(t.model.cohesion) << ' ' << int(t.model.rolling) << ' ' << t.model.bond_distance_factor
     << ' ' << t.model.bond_starts_unloaded << ' ' << t.model.bond_reform << '\n';
  if (t.periodic_sides) os << "periodic y\n";  // (walled bins keep the hashes they had)
  // Only when it differs from the particles' friction, for the same reason.
  if (t.soil.deposition_friction_deg >= 0 &&
      t.soil.deposition_friction_deg != m.friction_angle_deg)
    os << "deposition " << t.soil.deposition_friction_deg << '\n';
  const std::string s = os.str();
  Fnv1a h;
  h.bytes(s.data(), s.size());
  return h.h;
}

}  // namespace

double soil_bin_skin(const TillageSpec& t) {
  return std::max(0.4 * t.soil.radius_min,
                  1.05 * (t.model.bond_distance_factor - 1.0) * 2.0 * t.soil.radius_max);
}

World soil_bin_skeleton(const TillageSpec& t) {
  World w;
  Material soil = t.soil.particles;
  Material tool;  // the tool interface, as walls: friction delta, adhesion as cohesion
  tool.name = "tool_interface";
  tool.density = 7850;
  tool.youngs_modulus = 210e9;
  tool.poisson_ratio = 0.3;
  tool.friction_angle_deg = t.soil.soil_metal_friction_deg;
  tool.cohesion = t.soil.adhesion;
  Material smooth = tool;
  smooth.name = "frictionless_side";
  smooth.friction_angle_deg = 0;
  smooth.cohesion = 0;
  Material base = tool;  // a rough floor: the bed does not slide as a block
  base.name = "rough_base";
  base.friction_angle_deg = std::max(30.0, soil.friction_angle_deg);
  base.cohesion = 0;
  w.materials = {soil, tool, smooth, base};
  w.model = t.model;
  const double L = t.bin_length, W = t.bin_width;
  const std::uint16_t side = t.frictionless_sides ? kBinSmooth : kBinTool;
  w.walls = {plane("base", Vec3::Zero(), Vec3::UnitZ(), kBinBase),
             plane("x_start", Vec3::Zero(), Vec3::UnitX(), kBinSmooth),
             plane("x_end", Vec3(L, 0, 0), -Vec3::UnitX(), kBinSmooth),
             plane("side_left", Vec3(0, 0.5 * W, 0), -Vec3::UnitY(), side),
             plane("side_right", Vec3(0, -0.5 * W, 0), Vec3::UnitY(), side)};
  if (t.periodic_sides) {
    w.walls.resize(3);  // no side walls: y wraps over the width
    w.periodic.axis = 1;
    w.periodic.lo = -0.5 * W;
    w.periodic.hi = 0.5 * W;
  }
  w.nl.skin = soil_bin_skin(t);
  return w;
}

World make_soil_bin(const TillageSpec& t, SoilBinReport& rep) {
  World w = soil_bin_skeleton(t);
  if (t.soil.deposition_friction_deg >= 0)
    w.materials[kBinSoil].friction_angle_deg = t.soil.deposition_friction_deg;
  w.rng.reseed(t.seed);
  const double L = t.bin_length, W = t.bin_width, D = t.soil_depth;
  const double a = t.soil.radius_min, b = t.soil.radius_max;
  const double mean_r3 = b > a ? (std::pow(b, 4) - std::pow(a, 4)) / (4 * (b - a)) : a * a * a;
  GeneratorSpec g;
  g.region.type = "box";
  const double m = b * 1.01;  // keep seeds off the walls
  double fill = 2.6 * D;
  g.radius_min = a;
  g.radius_max = b;
  g.material = kBinSoil;
  // Seeds for a solid fraction of 0.62 to the depth, with margin for the trim.
  g.count = std::int64_t(std::ceil(0.62 * L * W * D / (4.0 / 3.0 * M_PI * mean_r3) * 1.15));
  fill = generate_hcp_raising_top(
      g, w, fill,
      [&](GeneratorSpec& gs, double top) {
        gs.region.min = Vec3(m, -0.5 * W + m, m);
        gs.region.max = Vec3(L - m, 0.5 * W - m, top);
      },
      "soil bin: cannot seed " + std::to_string(g.count) + " grains");
  w.prepare();
  w.dt = t.safety_factor * w.critical_time_step();
  w.local_damping = t.local_damping;
  const double fall = std::sqrt(2.0 * fill / 9.81);
  const char* label = t.progress ? "soil bin" : nullptr;
  rep.settle_time = settle(w, t.settle_kinetic_ratio, 2.0, fall, label);
  std::vector<char> remove(w.p.size(), 0);
  for (std::size_t i = 0; i < w.p.size(); ++i) remove[i] = w.p.x[i].z() > D;
  w.remove_particles(remove);
  w.rebuild_neighbours();
  rep.settle_time += settle(w, t.settle_kinetic_ratio, 0.3, 0.0, label);
  // Porosity of the bin to the mean surface: the top layer's grain tops.
  double solid = 0, top_sum = 0;
  std::size_t top_n = 0;
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    solid += 4.0 / 3.0 * M_PI * std::pow(w.p.r[i], 3);
    if (w.p.x[i].z() > D - 2 * b) top_sum += w.p.x[i].z() + w.p.r[i], ++top_n;
  }
  rep.surface_z = top_n ? top_sum / double(top_n) : D;
  rep.porosity = 1.0 - solid / (L * W * rep.surface_z);
  // Bulk density by the grains' density: the packing stays the deposited one.
  if (t.soil.bulk_density > 0) {
    const double rho_new = t.soil.bulk_density / (1.0 - rep.porosity);
    const double f = rho_new / w.materials[kBinSoil].density;
    w.materials[kBinSoil].density = rho_new;
    for (std::size_t i = 0; i < w.p.size(); ++i) {
      w.p.m[i] *= f;
      if (w.p.inv_m[i] > 0) w.p.inv_m[i] /= f, w.p.inv_I[i] /= f;
    }
    w.prepare();
    w.dt = std::min(w.dt, t.safety_factor * w.critical_time_step());
    rep.settle_time += settle(w, t.settle_kinetic_ratio, 0.3, 0.0, label);
  }
  rep.particle_density = w.materials[kBinSoil].density;
  rep.bulk_density = rep.particle_density * (1.0 - rep.porosity);
  if (t.model.cohesion == CohesionModel::bond) w.form_bonds();
  if (w.materials[kBinSoil].friction_angle_deg != t.soil.particles.friction_angle_deg) {
    w.materials[kBinSoil].friction_angle_deg = t.soil.particles.friction_angle_deg;
    w.prepare();  // settled and bonded as deposited; the pass runs at the soil's friction
  }
  for (auto& v : w.p.v) v.setZero();
  for (auto& om : w.p.w) om.setZero();
  w.local_damping = 0.0;
  rep.particles = w.p.size();
  rep.bonds = w.bond_count();
  return w;
}

World load_or_make_soil_bin(const TillageSpec& t, const std::string& cache_dir,
                            SoilBinReport& rep) {
  if (cache_dir.empty()) return make_soil_bin(t, rep);
  const std::uint64_t h = bin_hash(t);
  const fs::path base = fs::path(cache_dir) / ("bin-" + rs_hash_hex(h));
  const fs::path h5 = base.string() + ".h5", js = base.string() + ".json";
  if (fs::exists(h5) && fs::exists(js)) {
    World w = soil_bin_skeleton(t);
    w.prepare();
    RunState rs;
    load_checkpoint(h5.string(), w, rs, h);
    try {
      nlohmann::json j;
      std::ifstream(js) >> j;
      rep.particles = j.at("particles");
      rep.bonds = j.at("bonds");
      rep.surface_z = j.at("surface_z_m");
      rep.porosity = j.at("porosity");
      rep.particle_density = j.at("particle_density");
      rep.bulk_density = j.at("bulk_density");
      rep.settle_time = j.at("settle_time_s");
    } catch (const std::exception& e) {
      throw Error(js.string() + ": not a soil-bin report (" + e.what() +
                  "); delete it and its .h5 to make the bin again");
    }
    // The scaled density lives in the material table, which the file does not store.
    w.materials[kBinSoil].density = rep.particle_density;
    w.prepare();
    rep.reused = true;
    return w;
  }
  World w = make_soil_bin(t, rep);
  fs::create_directories(cache_dir);
  save_checkpoint(h5.string(), w, RunState{}, h);
  nlohmann::json j = {{"particles", rep.particles},
                      {"bonds", rep.bonds},
                      {"surface_z_m", rep.surface_z},
                      {"porosity", rep.porosity},
                      {"particle_density", rep.particle_density},
                      {"bulk_density", rep.bulk_density},
                      {"settle_time_s", rep.settle_time}};
  write_file_atomically(js, j.dump(2) + "\n");
  return w;
}

}  // namespace terron
