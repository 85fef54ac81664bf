// Benchmark: candidate search (grid vs FCL) and exact contact evaluation for spheres against a
// coarse (10 triangles) and a fine (20,000 triangles) 45-degree blade, sphere radius 1.25 mm,
// skin 0.5 mm, centres within radius + skin of the blade (the spheres a neighbour rebuild asks
// about). Prints ns per query and per contact evaluation.
//
// Timing is the thread's CPU time (CLOCK_THREAD_CPUTIME_ID), so other jobs on a shared
// machine inflate it less than wall time. Each mesh is run with the centres in random order
// and sorted along the blade (as the engine's cell-sorted particles would query it).
//
// Build (after the CMake build has made build/libterron_engine.a), from the repository root, as
// one line:
//   g++ -std=c++17 -O2 -march=native -DEIGEN_MAX_STATIC_ALIGN_BYTES=16 -fno-math-errno
//       -frounding-math -isystem /usr/include/eigen3 -I src tools/bench/bench_mesh_search.cpp
//       build/libterron_engine.a -lassimp -lfcl -lccd -lgmp -lmpfr -fopenmp
//       -o build/bench_mesh_search
// Run: build/bench_mesh_search [queries]   (default 200000)
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "geometry/mesh_contact.hpp"
#include "geometry/mesh_search.hpp"

using namespace terron;

namespace {

constexpr double kR = 1.25e-3, kSkin = 0.5e-3;

// 0.2 m wide, 0.1 m deep, inclined 45 degrees like a tillage blade.
TriangleMesh blade(int nu, int nv) {
  const double c = std::sqrt(0.5);
  return make_plate_mesh(Vec3(0, 0, 0), Vec3(0.2, 0, 0), Vec3(0, 0.1 * c, -0.1 * c), nu, nv);
}

std::vector<Vec3> centres_near(const TriangleMesh& m, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Vec3 o = m.vertices.front(), e1 = Vec3(0.2, 0, 0);
  const double c = std::sqrt(0.5);
  const Vec3 e2(0, 0.1 * c, -0.1 * c), nrm = e1.cross(e2).normalized();
  std::vector<Vec3> out(n);
  for (Vec3& p : out) {
    p = o + u(rng) * e1 + u(rng) * e2 + (2 * u(rng) - 1) * (kR + kSkin) * nrm;
  }
  return out;
}

double now_ns() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e9 * double(t.tv_sec) + double(t.tv_nsec);
}

struct SearchTiming {
  double ns_per_query;
  double mean_candidates;
};

SearchTiming time_search(const MeshSearch& s, const std::vector<Vec3>& centres) {
  std::vector<Index> out;
  std::size_t total = 0;
  for (int rep = 0; rep < 2; ++rep) {  // first pass warms caches, second is timed
    total = 0;
    const double t0 = now_ns();
    for (const Vec3& c : centres) {
      out.clear();
      s.candidates(c, kR + kSkin, out);
      total += out.size();
    }
    if (rep == 1) {
      return {(now_ns() - t0) / centres.size(), double(total) / centres.size()};
    }
  }
  return {};
}

void run(const char* name, const TriangleMesh& mesh, int n, bool sorted) {
  std::vector<Vec3> centres = centres_near(mesh, n, 42);
  if (sorted) {
    // Rows 3 mm apart along y, x within a row: a cell-sorted bed visits the tool like this.
    std::sort(centres.begin(), centres.end(), [](const Vec3& a, const Vec3& b) {
      const int ra = int(a.y() / 3e-3), rb = int(b.y() / 3e-3);
      return ra != rb ? ra < rb : a.x() < b.x();
    });
  }
  const GridMeshSearch grid(mesh, kR + kSkin);
  const FclMeshSearch fcl(mesh);
  const SearchTiming g = time_search(grid, centres);
  const SearchTiming f = time_search(fcl, centres);

  // Contacts over candidates found once (as between neighbour rebuilds).
  std::vector<std::vector<Index>> cand(centres.size());
  for (std::size_t i = 0; i < centres.size(); ++i) grid.candidates(centres[i], kR + kSkin, cand[i]);
  const MeshTopology topo(mesh);
  std::vector<MeshContact> out;
  std::size_t contacts = 0, spheres_touching = 0, spheres_multi = 0;
  double t_contact = 0.0;
  for (int rep = 0; rep < 2; ++rep) {
    contacts = spheres_touching = spheres_multi = 0;
    const double t0 = now_ns();
    for (std::size_t i = 0; i < centres.size(); ++i) {
      out.clear();
      sphere_mesh_contacts(mesh, topo, centres[i], kR, cand[i].data(), cand[i].size(), out);
      contacts += out.size();
      spheres_touching += !out.empty();
      spheres_multi += out.size() > 1;
    }
    t_contact = (now_ns() - t0) / centres.size();
  }
  std::printf("%-26s %-7s %8zu %12.1f %12.1f %10.2f %14.1f %10.3f %8zu\n", name,
              sorted ? "sorted" : "random", mesh.num_triangles(), g.ns_per_query, f.ns_per_query,
              g.mean_candidates, t_contact,
              spheres_touching ? double(contacts) / spheres_touching : 0.0, spheres_multi);
  if (g.mean_candidates != f.mean_candidates) {
    std::printf("  WARNING: grid and FCL found different candidate counts\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 200000;
  std::printf(
      "spheres r = %.2f mm, skin %.2f mm, %d queries per mesh, centres within r + skin "
      "of a 0.2 m x 0.1 m blade at 45 degrees\n",
      kR * 1e3, kSkin * 1e3, n);
  std::printf("%-26s %-7s %8s %12s %12s %10s %14s %10s %8s\n", "mesh", "order", "tris", "grid ns/q",
              "fcl ns/q", "cand/q", "contact ns/sph", "cont/touch", ">1 cont");
  for (bool sorted : {false, true}) {
    run("coarse blade (5x1 cells)", blade(5, 1), n, sorted);
    run("fine blade (100x100)", blade(100, 100), n, sorted);
  }
  return 0;
}
