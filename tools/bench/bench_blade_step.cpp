// Blade benchmark: the tool candidate search (FCL vs grid) inside whole steps of a tillage
// scene. A bed of spheres (radius 1.0-1.5 mm, 2650 kg/m^3, default 20,000) in a bin of four
// side planes and a floor, with a flat blade 60 mm wide and 50 mm along its slope, inclined
// 45 degrees, its edge 20 mm deep; the bed settles around the resting blade (under 100 g
// easing to 1 g, with local damping), then the blade
// moves at 1 m/s along +x. Each of four runs starts from the same settled bed: grid or FCL
// search on a coarse (10 triangles) or fine (20,000 triangles) blade of the same geometry.
//
// Prints, per run: ms per step (wall time over the timed steps), the fraction of it spent in
// the tool candidate search (World::tool_search_seconds, at neighbour-list rebuilds) and in
// the tool contact forces, rebuilds, and the tool's contacts and draft force at the end.
//
//   bench_blade_step [particles] [steps] [settle_steps] [threads] [repetitions]
//                                          (defaults 20000 1000 8000 1 3)
//
// Build: tools/bench/CMakeLists.txt has it (once the top level adds tools/bench); until then,
// after the CMake build has made build/libterron_engine.a, from the repository root, one line:
//   g++ -std=c++17 -O3 -march=native -DEIGEN_MAX_STATIC_ALIGN_BYTES=16 -fno-math-errno
//       -fopenmp -DTOML_EXCEPTIONS=1 -isystem /usr/include/eigen3 -I src
//       tools/bench/bench_blade_step.cpp build/libterron_engine.a -lassimp -lfcl -lccd -lgmp
//       -lmpfr -o build/bench_blade_step
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/rng.hpp"
#include "world/world.hpp"

using namespace terron;

namespace {

constexpr double kRmin = 1.0e-3, kRmax = 1.5e-3, kSkin = 5e-4;
constexpr double kBladeLength = 0.05, kDepth = 0.02, kSpeed = 1.0;
double blade_width = 0.06;  // narrowed to 80 % of the bin for small beds

// The blade's front face: edge along y at (x0, ., z0), rising backwards at 45 degrees.
TriangleMesh blade(int nu, int nv, double x0, double y0, double z0) {
  const double c = std::sqrt(0.5);
  return make_plate_mesh(Vec3(x0, y0, z0), Vec3(0, blade_width, 0),
                         Vec3(-kBladeLength * c, 0, kBladeLength * c), nu, nv);
}

Wall plane(const char* name, const Vec3& origin, const Vec3& normal) {
  Wall w;
  w.name = name;
  w.origin = origin;
  w.normal = normal;
  w.material = 1;
  return w;
}

struct Scene {
  World w;
  Vec3 edge;           // blade edge (x0, y0, z0)
  double depth = 0.0;  // of the edge below the bed's surface
};

// The bin and its spheres on a cubic lattice of spacing 2.04 r_max (bin 2:1 in x:y).
Scene make_bed(std::size_t n) {
  Scene s;
  World& w = s.w;
  Material soil;
  soil.name = "soil";
  soil.friction_angle_deg = 30.0;
  soil.damping_normal = soil.damping_tangential = 0.3;
  Material steel;  // Table 1 of the paper: soil-metal friction 15.3 deg, adhesion 5.42 kPa
  steel.name = "steel";
  steel.friction_angle_deg = 15.3;
  steel.cohesion = 5.42e3;
  w.materials = {soil, steel};
  w.nl.skin = kSkin;
  const double a = 2.04 * kRmax;
  const double side = std::cbrt(double(n) * a * a * a / 2.0);
  const int nx = int(std::ceil(2 * side / a)), ny = int(std::ceil(side / a));
  const double lx = nx * a, ly = ny * a;
  w.walls = {plane("floor", Vec3::Zero(), Vec3::UnitZ()), plane("xlo", Vec3::Zero(), Vec3::UnitX()),
             plane("xhi", Vec3(lx, 0, 0), -Vec3::UnitX()),
             plane("ylo", Vec3::Zero(), Vec3::UnitY()),
             plane("yhi", Vec3(0, ly, 0), -Vec3::UnitY())};
  Rng rng(11);
  for (std::uint32_t id = 0; id < n; ++id) {
    const int i = int(id % nx), j = int(id / nx % ny), k = int(id / (nx * ny));
    w.p.add(id, Vec3((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a), rng.uniform(kRmin, kRmax),
            2650.0, 0);
  }
  w.prepare();
  w.dt = 0.2 * w.critical_time_step();
  blade_width = std::min(0.06, 0.8 * ly);
  // The blade rises backwards by kBladeLength / sqrt(2); it stays clear of the back wall.
  s.edge = Vec3(kBladeLength * std::sqrt(0.5) + 0.15 * lx, 0.5 * (ly - blade_width), 0.0);
  return s;
}

// Settling under 100 g packs the loose lattice in a few thousand steps; gravity then falls
// linearly to 1 g (a sudden drop would let the compressed bed spring apart).
void settle(World& w, std::int64_t steps) {
  w.local_damping = 0.3;
  for (std::int64_t k = 0; k < steps + steps / 4; ++k) {
    const double f = k < steps / 2 ? 1.0 : std::max(0.0, 1.0 - double(k - steps / 2) / (steps / 2));
    w.gravity = Vec3(0, 0, -(1.0 + 99.0 * f) * 9.81);
    w.step();
  }
}

// The blade goes in with its edge kDepth (at most 60 % of the bed) below the surface; the
// spheres it would overlap are removed (the caller settles the bed around it again).
void insert_blade(Scene& s) {
  World& w = s.w;
  double top = 0.0;
  for (std::size_t i = 0; i < w.p.size(); ++i) top = std::max(top, w.p.x[i].z() + w.p.r[i]);
  s.depth = std::min(kDepth, 0.6 * top);
  s.edge.z() = top - s.depth;
  const TriangleMesh coarse = blade(5, 1, s.edge.x(), s.edge.y(), s.edge.z());
  const BruteForceMeshSearch clear(coarse);
  std::vector<char> remove(w.p.size(), 0);
  for (std::size_t i = 0; i < w.p.size(); ++i)
    remove[i] = !clear.candidates(w.p.x[i], w.p.r[i]).empty();
  w.tools.push_back(
      make_tool("blade", make_tool_shape(coarse, MeshSearchKind::kGrid, kRmax + kSkin), 1, s.edge));
  w.remove_particles(remove);
}

struct Result {
  double ms_per_step, search_fraction, force_fraction;
  std::size_t rebuilds, contacts;
  Vec3 force;
};

Result time_run(const Scene& scene, MeshSearchKind kind, int nu, int nv, std::int64_t steps) {
  World w = scene.w;  // the settled bed, copied
  Tool& t = w.tools[0];
  t.shape = make_tool_shape(blade(nu, nv, scene.edge.x(), scene.edge.y(), scene.edge.z()), kind,
                            kRmax + kSkin);
  // Triangle numbers differ between meshes: drop the old candidates, search again.
  t.cand.clear();
  t.cand_tris.clear();
  t.tri_start = {0};
  t.hist_start = {0};
  t.hist_key.clear();
  t.hist_shear.clear();
  t.hist_flags.clear();
  ToolMotion m;
  m.velocity = Vec3(kSpeed, 0, 0);
  t.set_motion(m, w.time);
  w.rebuild_neighbours();
  w.tool_search_seconds = w.tool_force_seconds = 0.0;
  const std::size_t builds0 = w.nl.builds;
  const auto t0 = std::chrono::steady_clock::now();
  w.run_steps(steps);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {1e3 * secs / double(steps), w.tool_search_seconds / secs, w.tool_force_seconds / secs,
          w.nl.builds - builds0,      w.tools[0].contacts,          w.tools[0].force};
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 20000;
  const std::int64_t steps = argc > 2 ? std::strtoll(argv[2], nullptr, 10) : 1000;
  const std::int64_t settle_steps = argc > 3 ? std::strtoll(argv[3], nullptr, 10) : 8000;
  const int threads = argc > 4 ? std::atoi(argv[4]) : 1;
  const int reps = argc > 5 ? std::atoi(argv[5]) : 3;
  omp_set_num_threads(threads);
  Scene scene = make_bed(n);
  const std::size_t made = scene.w.p.size();
  settle(scene.w, settle_steps);
  insert_blade(scene);
  settle(scene.w, settle_steps / 2);
  scene.w.local_damping = 0.0;
  scene.w.step();
  std::printf(
      "bed: %zu particles (%zu before the blade went in), dt = %.3g s, %d threads, settled "
      "over %lld steps: %.2f contacts per particle (each counted once)\n"
      "blade: %.0f mm wide, 45 degrees, edge %.1f mm deep, %.1f m/s; %lld timed steps "
      "(%.2f mm of travel), best of %d\n",
      scene.w.p.size(), made, scene.w.dt, omp_get_max_threads(),
      (long long)(settle_steps + settle_steps / 4 + settle_steps / 2 + settle_steps / 8),
      double(scene.w.contact_count()) / double(scene.w.p.size()), blade_width * 1e3,
      1e3 * scene.depth, kSpeed, (long long)steps, 1e3 * kSpeed * scene.w.dt * double(steps), reps);
  std::printf("%-6s %-7s %9s %11s %14s %12s %9s %9s %11s\n", "search", "mesh", "triangles",
              "ms/step", "tool search %", "tool force %", "rebuilds", "contacts", "draft [N]");
  struct Config {
    const char* name;
    MeshSearchKind kind;
    const char* mesh;
    int nu, nv;
  };
  const Config configs[] = {{"grid", MeshSearchKind::kGrid, "coarse", 5, 1},
                            {"fcl", MeshSearchKind::kFcl, "coarse", 5, 1},
                            {"grid", MeshSearchKind::kGrid, "fine", 100, 100},
                            {"fcl", MeshSearchKind::kFcl, "fine", 100, 100}};
  // Repetitions interleave the configurations; the fastest run of each is kept, as the one
  // least disturbed by other jobs on a shared machine.
  Result best[4];
  for (int r = 0; r < reps; ++r)
    for (int c = 0; c < 4; ++c) {
      const Result res = time_run(scene, configs[c].kind, configs[c].nu, configs[c].nv, steps);
      if (r == 0 || res.ms_per_step < best[c].ms_per_step) best[c] = res;
    }
  for (int c = 0; c < 4; ++c) {
    const Config& k = configs[c];
    const Result& r = best[c];
    std::printf("%-6s %-7s %9d %11.3f %14.2f %12.2f %9zu %9zu %11.4g\n", k.name, k.mesh,
                2 * k.nu * k.nv, r.ms_per_step, 100 * r.search_fraction, 100 * r.force_fraction,
                r.rebuilds, r.contacts, -r.force.x());
  }
  return 0;
}
