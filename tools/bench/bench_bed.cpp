// Dense-bed benchmark: about 50,000 spheres (radius 1.0-1.5 mm, 2650 kg/m^3)
// settled under gravity in a box of six plane walls, then timed over a fixed
// number of steps with every contact active (no local damping, gravity on).
//
//   bench_bed --particles 50000 --steps 2000 --out DIR [--threads N]
//             [--settle-only | --time-only] [--settle-factor F] [--settle-max-time T]
//
// Settling: lattice start, gravity, Cundall local damping 0.3, dt = 0.5 x
// critical (--settle-factor; the timing run always uses --dt-factor, 0.2),
// until the mean speed is below 1e-3 m/s (--settle-speed) or the simulated
// time reaches --settle-max-time (2 s). About 110,000 steps for 50,000 spheres.
// The settled bed is written to DIR/bed.txt and reused when present, so a
// timing run of terron and one of LIGGGHTS start from identical particles;
// DIR/liggghts_bed.data and DIR/liggghts_vars.in hold the same bed and
// parameters for tools/bench/liggghts_bed.in (see run_bed_vs_liggghts.sh).
// A timing run prints particle-steps per second and World::timer's seconds
// per phase, and writes the numbers as key=value lines to
// DIR/terron_threads<N>.txt.
//
// --blade T puts a flat blade into the settled bed for the timing (issue 16's blade bin):
// 45 degrees, 60 mm wide (at most 80 % of the box) and 50 mm along its slope (less in a box
// under 64 mm long), its edge 20 mm below the bed's top, moving along +x at 1 m/s, as T triangles
// (10: 5 x 1 cells; 2 n^2: n x n cells) of one rectangle; the spheres within 0.1 mm of it are
// removed. The same blade goes to the peer as DIR/blade.stl (ASCII, metres) with
// DIR/liggghts_tool.in, and the data file holds the bed without the removed spheres, so both codes
// start from the same state.
#include <omp.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "geometry/mesh_contact.hpp"
#include "world/world.hpp"

using namespace terron;

namespace {

constexpr double kRmin = 1.0e-3, kRmax = 1.5e-3, kDensity = 2650.0;
constexpr double kYoung = 53.9e6, kPoisson = 0.28, kFrictionDeg = 30.0, kBeta = 0.3;
constexpr double kSkin = 5e-4, kGravity = 9.81;
constexpr double kBladeLength = 0.05, kBladeDepth = 0.02, kBladeSpeed = 1.0;
constexpr double kBladeClearance = 1e-4;   // spheres nearer the blade than this are removed
constexpr std::int64_t kDraftEvery = 100;  // steps between the blade's draft samples

struct Options {
  std::size_t particles = 50000;
  std::int64_t steps = 2000;
  std::string out = "bench_bed_out";
  int threads = 0;  // 0: leave OpenMP's default (OMP_NUM_THREADS)
  bool settle_only = false, time_only = false;
  double dt_factor = 0.2;        // timing run: dt = factor * World::critical_time_step()
  double settle_factor = 0.5;    // settling run's factor: a static bed only needs a stable dt
  double settle_max_time = 2.0;  // [s] simulated time limit of the settling run
  double settle_speed = 1e-3;    // [m/s] mean particle speed that counts as settled
  int blade_triangles = 0;       // 0: no blade; 10, or 2 n^2 for an n x n plate
  bool scalar_law = false;       // the pair law one pair at a time (World::lane_law off)
  long records_up_to = -1;       // World::pair_records_up_to (-1: its default)
};

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr,
               "bench_bed: %s\nusage: bench_bed --particles N --steps S --out DIR [--threads T]\n"
               "                 [--settle-only | --time-only] [--dt-factor F]\n"
               "                 [--settle-factor F] [--settle-max-time SECONDS]\n"
               "                 [--settle-speed M_PER_S] [--blade TRIANGLES] [--scalar-law]\n"
               "                 [--records-up-to PARTICLES]\n",
               msg);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    auto val = [&]() -> std::string {
      if (a + 1 >= argc) usage(("missing value after " + k).c_str());
      return argv[++a];
    };
    try {
      if (k == "--particles")
        o.particles = std::stoul(val());
      else if (k == "--steps")
        o.steps = std::stoll(val());
      else if (k == "--out")
        o.out = val();
      else if (k == "--threads")
        o.threads = std::stoi(val());
      else if (k == "--settle-only")
        o.settle_only = true;
      else if (k == "--time-only")
        o.time_only = true;
      else if (k == "--dt-factor")
        o.dt_factor = std::stod(val());
      else if (k == "--settle-factor")
        o.settle_factor = std::stod(val());
      else if (k == "--settle-max-time")
        o.settle_max_time = std::stod(val());
      else if (k == "--settle-speed")
        o.settle_speed = std::stod(val());
      else if (k == "--blade")
        o.blade_triangles = std::stoi(val());
      else if (k == "--scalar-law")
        o.scalar_law = true;
      else if (k == "--records-up-to")
        o.records_up_to = std::stol(val());
      else if (k == "-h" || k == "--help")
        usage("help");
      else
        usage(("unknown option " + k).c_str());
    } catch (const std::invalid_argument&) {
      usage(("bad value for " + k).c_str());
    }
  }
  if (o.settle_only && o.time_only) usage("--settle-only and --time-only exclude each other");
  if (o.particles < 8) usage("--particles must be at least 8");
  if (o.steps < 1) usage("--steps must be positive");
  if (o.records_up_to < -1) usage("--records-up-to must be 0 or more particles");
  if (o.blade_triangles != 0 && o.blade_triangles != 10) {
    const int n = int(std::lround(std::sqrt(o.blade_triangles / 2.0)));
    if (n < 1 || 2 * n * n != o.blade_triangles)
      usage("--blade: expected 10 or 2 n^2 triangles (2, 8, 18, ..., 20000)");
  }
  return o;
}

// The box: six planes with inward normals, x,y in [0, L], z in [0, H].
struct Box {
  double lx = 0, ly = 0, h = 0;
};

Material soil() {
  Material m;
  m.name = "soil";
  m.density = kDensity;
  m.youngs_modulus = kYoung;
  m.poisson_ratio = kPoisson;
  m.friction_angle_deg = kFrictionDeg;
  m.damping_normal = kBeta;
  m.damping_tangential = kBeta;
  return m;
}

Wall plane(const char* name, const Vec3& origin, const Vec3& normal) {
  Wall w;
  w.name = name;
  w.shape = WallShape::plane;
  w.origin = origin;
  w.normal = normal;
  w.material = 0;
  return w;
}

void set_box(World& w, const Box& b) {
  w.walls.clear();
  w.walls.push_back(plane("xlo", Vec3(0, 0, 0), Vec3::UnitX()));
  w.walls.push_back(plane("xhi", Vec3(b.lx, 0, 0), -Vec3::UnitX()));
  w.walls.push_back(plane("ylo", Vec3(0, 0, 0), Vec3::UnitY()));
  w.walls.push_back(plane("yhi", Vec3(0, b.ly, 0), -Vec3::UnitY()));
  w.walls.push_back(plane("zlo", Vec3(0, 0, 0), Vec3::UnitZ()));
  w.walls.push_back(plane("zhi", Vec3(0, 0, b.h), -Vec3::UnitZ()));
}

void setup_world(World& w) {
  w.materials = {soil()};
  w.model = ContactModel{};  // Hentz normal, viscous damping, history tangential, no cohesion
  w.gravity = Vec3(0, 0, -kGravity);
  w.nl.skin = kSkin;
}

// Particles on a lattice whose nearest neighbours are 2 r_max 1.02 apart:
// square layers of that spacing, every other layer shifted by half a spacing
// and the layers s/sqrt(2) apart (so spheres drop into the hollows of the
// layer below instead of standing in columns), each sphere shifted at random
// in its layer's plane by less than its clearance (so none overlap), in a
// square box sized for a bed about as deep as wide.
Box make_lattice(World& w, std::size_t n) {
  Rng rng(42);
  const double s = 2.0 * kRmax * 1.02;
  const double mean_r3 = (std::pow(kRmax, 4) - std::pow(kRmin, 4)) / (4.0 * (kRmax - kRmin));
  const double solid = double(n) * 4.0 / 3.0 * M_PI * mean_r3;
  const double side = std::cbrt(solid / 0.6);  // packing fraction of a poured bed ~0.6
  const int nx = std::max(2, int(std::round(side / s)));
  // Shifted layers hold one sphere fewer per row.
  const std::size_t per2 = std::size_t(nx) * nx + std::size_t(nx - 1) * (nx - 1);
  const int nz = int(2 * ((n + per2 - 1) / per2));
  Box b;
  b.lx = b.ly = nx * s;
  const double dz = s / std::sqrt(2.0);
  b.h = (nz - 1) * dz + 2.0 * s;
  std::size_t k = 0;
  for (int iz = 0; iz < nz && k < n; ++iz) {
    const int odd = iz % 2, m = nx - odd;
    const double shift = odd ? s : 0.5 * s;
    for (int iy = 0; iy < m && k < n; ++iy)
      for (int ix = 0; ix < m && k < n; ++ix, ++k) {
        const double r = rng.uniform(kRmin, kRmax);
        const double play = (0.5 * s - r) / std::sqrt(2.0);  // |shift| < s/2 - r
        const Vec3 c(shift + ix * s + rng.uniform(-play, play),
                     shift + iy * s + rng.uniform(-play, play), 0.5 * s + iz * dz);
        w.p.add(std::uint32_t(k), c, r, kDensity, 0);
      }
  }
  return b;
}

// Peak resident memory of this process [bytes] (VmHWM of /proc/self/status), 0 if unknown.
double peak_resident_bytes() {
  std::ifstream in("/proc/self/status");
  std::string key;
  double kb = 0;
  while (in >> key) {
    if (key == "VmHWM:") {
      in >> kb;
      return kb * 1024.0;
    }
    in.ignore(1 << 16, '\n');
  }
  return 0;
}

double mean_speed(const World& w) {
  double s = 0;
  for (const auto& v : w.p.v) s += v.norm();
  return w.p.size() ? s / double(w.p.size()) : 0.0;
}

struct ContactStats {
  std::size_t pair = 0, wall = 0;
  double kn_sum = 0;         // terron k_n over particle-particle contacts
  double kn_liggghts_c = 0;  // LIGGGHTS hooke k_n / V^0.4 summed over the same contacts
  double wall_kn_sum = 0, wall_liggghts_c = 0;
};

// LIGGGHTS 3.8 `model hooke`: k_n = 16/15 sqrt(R) Y* (15 m* V^2 / (16 sqrt(R) Y*))^(1/5),
// Y* = 1/((1-nu_i^2)/Y_i + (1-nu_j^2)/Y_j); R = r_i r_j/(r_i + r_j), m* = m_i m_j/(m_i + m_j)
// (wall: R = r_i, m* = m_i). Returns k_n / V^0.4.
double liggghts_hooke_coef(double reff, double meff) {
  const double yeff = 1.0 / (2.0 * (1.0 - kPoisson * kPoisson) / kYoung);
  const double sq = std::sqrt(reff);
  return 16.0 / 15.0 * sq * yeff * std::pow(15.0 * meff / (16.0 * sq * yeff), 0.2);
}

ContactStats contact_stats(const World& w) {
  ContactStats c;
  const auto& p = w.p;
  for (std::size_t k = 0; k < w.nl.size(); ++k) {
    const Index i = w.nl.pi[k], j = w.nl.pj[k];
    const double s = p.r[i] + p.r[j];
    if ((p.x[j] - p.x[i]).squaredNorm() >= s * s) continue;
    ++c.pair;
    c.kn_sum += w.pair_kn(i, j);
    c.kn_liggghts_c +=
        liggghts_hooke_coef(p.r[i] * p.r[j] / s, p.m[i] * p.m[j] / (p.m[i] + p.m[j]));
  }
  for (const auto& wl : w.walls)
    for (Index i : wl.cand)
      if (wl.hit(p.x[i], p.r[i]).delta > 0) {
        ++c.wall;
        c.wall_kn_sum += w.wall_kn(i, wl);
        c.wall_liggghts_c += liggghts_hooke_coef(p.r[i], p.m[i]);
      }
  return c;
}

// --- bed file -------------------------------------------------------------

void save_bed(const std::string& path, const World& w, const Box& b) {
  std::ofstream f(path + ".tmp");
  if (!f) throw std::runtime_error("cannot write " + path);
  f << "# terron bench_bed settled bed v1: box, then id r x y z vx vy vz wx wy wz [SI]\n";
  f << std::setprecision(17);
  f << "box " << b.lx << ' ' << b.ly << ' ' << b.h << '\n';
  f << "particles " << w.p.size() << '\n';
  for (std::size_t i = 0; i < w.p.size(); ++i) {
    const auto& x = w.p.x[i];
    const auto& v = w.p.v[i];
    const auto& o = w.p.w[i];
    f << w.p.id[i] << ' ' << w.p.r[i] << ' ' << x.x() << ' ' << x.y() << ' ' << x.z() << ' '
      << v.x() << ' ' << v.y() << ' ' << v.z() << ' ' << o.x() << ' ' << o.y() << ' ' << o.z()
      << '\n';
  }
  f.close();
  if (!f || std::rename((path + ".tmp").c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot write " + path);
}

Box load_bed(const std::string& path, World& w) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path);
  std::string line, key;
  std::getline(f, line);  // comment
  Box b;
  std::size_t n = 0;
  f >> key >> b.lx >> b.ly >> b.h;
  if (key != "box") throw std::runtime_error(path + ": expected 'box'");
  f >> key >> n;
  if (key != "particles") throw std::runtime_error(path + ": expected 'particles'");
  for (std::size_t k = 0; k < n; ++k) {
    std::uint32_t id;
    double r;
    Vec3 x, v, o;
    f >> id >> r >> x.x() >> x.y() >> x.z() >> v.x() >> v.y() >> v.z() >> o.x() >> o.y() >> o.z();
    if (!f) throw std::runtime_error(path + ": truncated at particle " + std::to_string(k));
    w.p.add(id, x, r, kDensity, 0);
    w.p.v.back() = v;
    w.p.w.back() = o;
  }
  return b;
}

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// --- blade (--blade) ----------------------------------------------------------

double bed_top(const World& w) {
  double top = 0.0;
  for (std::size_t i = 0; i < w.p.size(); ++i) top = std::max(top, w.p.x[i].z() + w.p.r[i]);
  return top;
}

// The blade's front face: its edge along y, kBladeDepth (at most 60 % of the bed) below the
// bed's top, rising backwards at 45 degrees to 2 r_max short of the back wall (x = 0), so that
// it has the box ahead of it; in a small box it is shorter, its edge at most 0.6 of the box
// length from the back wall (the 20,000-sphere box keeps the full 50 mm).
TriangleMesh blade_mesh(const Box& b, double top, int triangles) {
  const double width = std::min(0.06, 0.8 * b.ly), c = std::sqrt(0.5);
  const double length = std::min(kBladeLength, (0.6 * b.lx - 2.0 * kRmax) / c);
  const Vec3 edge(length * c + 2.0 * kRmax, 0.5 * (b.ly - width),
                  top - std::min(kBladeDepth, 0.6 * top));
  const int nu = triangles == 10 ? 5 : int(std::lround(std::sqrt(triangles / 2.0)));
  const int nv = triangles == 10 ? 1 : nu;
  return make_plate_mesh(edge, Vec3(0, width, 0), Vec3(-length * c, 0, length * c), nu, nv);
}

// Removes the spheres the blade would overlap, adds it as a tool moving along +x at
// kBladeSpeed, and returns its mesh (world frame). The removal tests the 10-triangle plate,
// the same rectangle as any finer one, so every mesh starts from the same spheres.
TriangleMesh insert_blade(World& w, const Box& b, int triangles) {
  const double top = bed_top(w);
  const TriangleMesh coarse = blade_mesh(b, top, 10);
  std::vector<char> remove(w.p.size(), 0);
  for (std::size_t i = 0; i < w.p.size(); ++i)
    for (std::size_t t = 0; t < coarse.num_triangles() && !remove[i]; ++t) {
      const Vec3 q = closest_point_on_triangle(w.p.x[i], coarse.corner(t, 0), coarse.corner(t, 1),
                                               coarse.corner(t, 2))
                         .point;
      remove[i] = (w.p.x[i] - q).norm() < w.p.r[i] + kBladeClearance;
    }
  const TriangleMesh mesh = blade_mesh(b, top, triangles);
  w.tools.push_back(make_tool("blade", make_tool_shape(mesh, MeshSearchKind::kGrid, kRmax + kSkin),
                              0, mesh.vertices[0]));
  ToolMotion motion;
  motion.velocity = Vec3(kBladeSpeed, 0, 0);
  w.tools.back().set_motion(motion, w.time);
  w.remove_particles(remove);  // rebuilds the neighbour lists and the blade's candidates
  return mesh;
}

// With a blade the lid goes up to 2 r_max above the blade's top: the soil it lifts must not
// meet a lid the bed alone would not have needed.
Box box_for(const World& w, Box b, int blade_triangles) {
  if (blade_triangles > 0)
    b.h = std::max(b.h, blade_mesh(b, bed_top(w), 10).bounds().max.z() + 2.0 * kRmax);
  return b;
}

// The bed loaded into a world of its box, prepared, with the blade (if any) inserted.
struct Scene {
  Box box;
  TriangleMesh blade;
};
Scene load_scene(const std::string& bed, World& w, int blade_triangles) {
  setup_world(w);
  Scene s;
  const Box loaded = load_bed(bed, w);
  s.box = box_for(w, loaded, blade_triangles);
  set_box(w, s.box);
  w.prepare();
  if (blade_triangles > 0) s.blade = insert_blade(w, s.box, blade_triangles);
  return s;
}

void write_stl(const std::string& path, const TriangleMesh& m) {
  std::ofstream f(path);
  f << std::setprecision(17) << "solid blade\n";
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    const Vec3 &a = m.corner(t, 0), &b = m.corner(t, 1), &c = m.corner(t, 2);
    const Vec3 n = (b - a).cross(c - a).normalized();
    f << "facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\nouter loop\n";
    for (const Vec3* v : {&a, &b, &c})
      f << "vertex " << v->x() << ' ' << v->y() << ' ' << v->z() << '\n';
    f << "endloop\nendfacet\n";
  }
  f << "endsolid blade\n";
  if (!f) throw std::runtime_error("cannot write " + path);
}

// DIR/liggghts_tool.in: the blade as a moving mesh wall of the walls' material (with its
// force, for the draft), or nothing; liggghts_bed.in includes it and prints v_draft.
void write_liggghts_tool(const std::string& dir, const TriangleMesh* blade) {
  std::ofstream f(dir + "/liggghts_tool.in");
  if (blade) {
    write_stl(dir + "/blade.stl", *blade);
    f << "# written by bench_bed: the blade, " << blade->num_triangles() << " triangles\n"
      << "fix blade all mesh/surface/stress file ${dir}/blade.stl type 1\n"
      << "fix wblade all wall/gran model hooke tangential history mesh n_meshes 1 meshes blade\n"
      << "fix mblade all move/mesh mesh blade linear " << kBladeSpeed << " 0 0\n"
      << "variable draft equal -f_blade[1]\n"
      << "fix dblade all ave/time " << kDraftEvery << " 1 " << kDraftEvery
      << " v_draft file ${dir}/liggghts_draft.txt\n";
  } else {
    f << "# written by bench_bed: no tool\nvariable draft equal 0\n";
  }
  if (!f) throw std::runtime_error("cannot write " + dir + "/liggghts_tool.in");
}

// LIGGGHTS data file (atom_style sphere: id type diameter density x y z; and
// Velocities: id vx vy vz wx wy wz), and the variables its input reads.
void write_liggghts(const std::string& dir, const World& w, const Box& b, double dt,
                    std::int64_t steps, const ContactStats& cs, const TriangleMesh* blade) {
  const double margin = 2.0 * kRmax;  // the box only has to contain the atoms (and the blade)
  write_liggghts_tool(dir, blade);
  {
    std::ofstream f(dir + "/liggghts_bed.data");
    f << std::setprecision(17);
    f << "LIGGGHTS data file: terron bench_bed settled bed\n\n";
    f << w.p.size() << " atoms\n1 atom types\n\n";
    f << -margin << ' ' << b.lx + margin << " xlo xhi\n";
    f << -margin << ' ' << b.ly + margin << " ylo yhi\n";
    f << -margin << ' ' << b.h + margin << " zlo zhi\n\nAtoms\n\n";
    for (std::size_t i = 0; i < w.p.size(); ++i) {
      const auto& x = w.p.x[i];
      f << i + 1 << " 1 " << 2.0 * w.p.r[i] << ' ' << kDensity << ' ' << x.x() << ' ' << x.y()
        << ' ' << x.z() << '\n';
    }
    f << "\nVelocities\n\n";
    for (std::size_t i = 0; i < w.p.size(); ++i) {
      const auto& v = w.p.v[i];
      const auto& o = w.p.w[i];
      f << i + 1 << ' ' << v.x() << ' ' << v.y() << ' ' << v.z() << ' ' << o.x() << ' ' << o.y()
        << ' ' << o.z() << '\n';
    }
    if (!f) throw std::runtime_error("cannot write " + dir + "/liggghts_bed.data");
  }
  // characteristicVelocity V so that LIGGGHTS's mean k_n over the bed's
  // particle-particle contacts equals terron's (k_n grows like V^0.4).
  const double kn_t = cs.kn_sum / double(std::max<std::size_t>(cs.pair, 1));
  const double c_l = cs.kn_liggghts_c / double(std::max<std::size_t>(cs.pair, 1));
  const double vchar = std::pow(kn_t / c_l, 2.5);
  const double e = std::exp(-kBeta * M_PI / std::sqrt(1.0 - kBeta * kBeta));
  std::ofstream f(dir + "/liggghts_vars.in");
  f << std::setprecision(17);
  f << "# written by bench_bed: the bed's box, time step and contact parameters\n";
  f << "variable dt equal " << dt << '\n';
  f << "variable steps equal " << steps << '\n';
  f << "variable skin equal " << kSkin << '\n';
  f << "variable youngs equal " << kYoung << '\n';
  f << "variable poisson equal " << kPoisson << '\n';
  f << "variable restitution equal " << e << "  # exp(-beta pi/sqrt(1-beta^2)), beta " << kBeta
    << '\n';
  f << "variable friction equal " << std::tan(kFrictionDeg * M_PI / 180.0) << '\n';
  f << "variable vchar equal " << vchar << "  # LIGGGHTS mean k_n " << c_l * std::pow(vchar, 0.4)
    << " N/m = terron mean k_n\n";
  f << "variable gravity equal " << kGravity << '\n';
  f << "variable xlo equal 0\nvariable xhi equal " << b.lx << '\n';
  f << "variable ylo equal 0\nvariable yhi equal " << b.ly << '\n';
  f << "variable zlo equal 0\nvariable zhi equal " << b.h << '\n';
  if (!f) throw std::runtime_error("cannot write " + dir + "/liggghts_vars.in");

  // Both stiffnesses, for the comparison table.
  std::ofstream g(dir + "/bed_info.txt");
  const double ks_ratio = w.pair_constants(0, 0).ks_ratio;
  const double nw = double(std::max<std::size_t>(cs.wall, 1));
  g << std::setprecision(8);
  g << "particles=" << w.p.size() << "\ndt=" << dt << "\nskin=" << kSkin
    << "\ncontacts_per_particle=" << double(cs.pair) / double(w.p.size())
    << "\nwall_contacts=" << cs.wall << "\nkn_terron=" << kn_t << "\nks_terron=" << ks_ratio * kn_t
    << "\nkn_liggghts=" << c_l * std::pow(vchar, 0.4)
    << "\nkt_liggghts=" << c_l * std::pow(vchar, 0.4) << "\nkn_wall_terron=" << cs.wall_kn_sum / nw
    << "\nkn_wall_liggghts=" << cs.wall_liggghts_c / nw * std::pow(vchar, 0.4)
    << "\ncharacteristic_velocity=" << vchar << "\nrestitution=" << e << '\n';
  if (!g) throw std::runtime_error("cannot write " + dir + "/bed_info.txt");
}

// --- settling ---------------------------------------------------------------

Box settle(World& w, const Options& o) {
  Box b = make_lattice(w, o.particles);
  set_box(w, b);
  w.prepare();
  w.dt = o.settle_factor * w.critical_time_step();
  w.local_damping = 0.3;
  const double fall = std::sqrt(2.0 * b.h / kGravity);  // nothing settles sooner
  std::printf(
      "settling %zu spheres in a %.1f x %.1f x %.1f mm box, dt %.4g s (%.2f x critical), "
      "local damping %.2f\n",
      w.p.size(), b.lx * 1e3, b.ly * 1e3, b.h * 1e3, w.dt, o.settle_factor, w.local_damping);
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t chunk = std::max<std::int64_t>(1, std::int64_t(0.005 / w.dt));
  double v = 0;
  for (;;) {
    w.run_steps(chunk);
    v = mean_speed(w);
    double ztop = 0;
    for (std::size_t i = 0; i < w.p.size(); ++i) ztop = std::max(ztop, w.p.x[i].z() + w.p.r[i]);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  t %.3f s  step %lld  mean speed %.3g m/s  top %.1f mm  contacts %zu  (%.0f s)\n",
                w.time, (long long)w.step_count, v, ztop * 1e3, w.contact_count(), wall_s);
    std::fflush(stdout);
    if (w.time > fall && v < o.settle_speed) break;
    if (w.time >= o.settle_max_time) {
      std::printf("settling stopped at the time limit (%.3g s) with mean speed %.3g m/s\n",
                  o.settle_max_time, v);
      break;
    }
  }
  // The timing box: the same walls with the lid lowered to just above the bed
  // (the empty upper half of the settling box only costs the peer empty bins).
  double ztop = 0;
  for (std::size_t i = 0; i < w.p.size(); ++i) ztop = std::max(ztop, w.p.x[i].z() + w.p.r[i]);
  b.h = std::min(b.h, ztop + 2.0 * kRmax);
  std::printf(
      "settled: t %.3f s, %lld steps, mean speed %.3g m/s, bed top %.2f mm, lid at %.2f mm\n",
      w.time, (long long)w.step_count, v, ztop * 1e3, b.h * 1e3);
  return b;
}

// --- timing ----------------------------------------------------------------

int time_run(const Options& o, const std::string& bed) {
  World w;
  const Box b = load_scene(bed, w, o.blade_triangles).box;
  w.local_damping = 0.0;
  w.lane_law = !o.scalar_law;
  if (o.records_up_to >= 0) w.pair_records_up_to = std::size_t(o.records_up_to);
  w.dt = o.dt_factor * w.critical_time_step();
  const ContactStats c0 = contact_stats(w);
  const int threads = omp_get_max_threads();
  const std::size_t n = w.p.size();
  const std::size_t builds0 = w.nl.builds;
  w.timer = PhaseTimer{};
  const auto t0 = std::chrono::steady_clock::now();
  // With a blade, its draft every kDraftEvery steps, averaged over the run's second half
  // (the peer writes its own at the same steps: fix ave/time in liggghts_tool.in).
  double draft_sum = 0.0;
  int draft_samples = 0;
  // Without a blade, one call for all the steps (the loop advances by the steps it ran).
  for (std::int64_t k = 0, n = 0; k < o.steps; k += n) {
    n = w.tools.empty() ? o.steps : std::min(kDraftEvery, o.steps - k);
    w.run_steps(n);
    if (!w.tools.empty() && 2 * (k + n) > o.steps) {
      draft_sum -= w.tools[0].force.x();
      ++draft_samples;
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ContactStats c1 = contact_stats(w);
  const std::size_t builds = w.nl.builds - builds0;
  const double psteps = double(n) * double(o.steps) / secs;
  const double cpp = 0.5 * double(c0.pair + c1.pair) / double(n);
  const double contacts = 0.5 * double(c0.pair + c1.pair + c0.wall + c1.wall);
  const double ns_contact = secs / (contacts * double(o.steps)) * 1e9;
  const double kn_mean = c1.kn_sum / double(std::max<std::size_t>(c1.pair, 1));
  const double ks_mean = kn_mean * w.pair_constants(0, 0).ks_ratio;

  std::printf("terron bench_bed: %zu particles, %lld steps, %d thread%s\n", n, (long long)o.steps,
              threads, threads == 1 ? "" : "s");
  std::printf("  dt                       %.6g s (%.2f x critical %.6g s)\n", w.dt, o.dt_factor,
              w.critical_time_step());
  std::printf("  box                      %.2f x %.2f x %.2f mm, skin %.2f mm\n", b.lx * 1e3,
              b.ly * 1e3, b.h * 1e3, kSkin * 1e3);
  std::printf(
      "  contacts/particle        %.3f (start %.3f, end %.3f; particle-particle, each once)\n", cpp,
      double(c0.pair) / n, double(c1.pair) / n);
  std::printf("  wall contacts            %zu -> %zu\n", c0.wall, c1.wall);
  std::printf("  neighbour pairs          %zu, list builds %zu\n", w.nl.size(), builds);
  std::printf("  mean k_n (pairs)         %.4g N/m, k_s %.4g N/m; walls %.4g N/m\n", kn_mean,
              ks_mean, c1.wall_kn_sum / double(std::max<std::size_t>(c1.wall, 1)));
  std::printf("  wall seconds             %.3f\n", secs);
  std::printf("  particle-steps/s         %.4g\n", psteps);
  std::printf("  ns per contact-step      %.2f (pair + wall contacts)\n", ns_contact);
  std::printf("  mean speed at end        %.3g m/s\n", mean_speed(w));
  const Tool* blade = w.tools.empty() ? nullptr : &w.tools[0];
  if (blade)
    std::printf(
        "  blade                    %zu triangles, %.2f mm of travel, %zu contacts at "
        "the end, draft %.4g N (the soil's force along -x; mean of the second half's "
        "%d samples %.4g N)\n",
        blade->shape->mesh().num_triangles(), 1e3 * kBladeSpeed * w.dt * double(o.steps),
        blade->contacts, -blade->force.x(), draft_samples, draft_sum / std::max(draft_samples, 1));
  std::printf("  state hash at end        %016llx (the same for any thread count)\n",
              (unsigned long long)w.state_hash());
  std::printf("  peak resident memory     %.1f MB (%.0f bytes per particle, all included)\n",
              peak_resident_bytes() / 1e6, peak_resident_bytes() / double(n));
  std::printf("  %-14s %10s %8s %12s\n", "phase", "seconds", "share", "us/step");
  const double total = w.timer.total();
  for (int ph = 0; ph < int(Phase::count); ++ph) {
    const double s = w.timer.seconds[ph];
    std::printf("  %-14s %10.3f %7.1f%% %12.2f\n", phase_name(Phase(ph)), s,
                total > 0 ? 100.0 * s / total : 0.0, s / double(o.steps) * 1e6);
  }
  std::printf("  %-14s %10.3f %7.1f%% %12.2f\n", "total", total, 100.0,
              total / double(o.steps) * 1e6);

  const std::string res = o.out + "/terron_threads" + std::to_string(threads) + ".txt";
  std::ofstream f(res);
  f << std::setprecision(8);
  f << "threads=" << threads << "\nparticles=" << n << "\nsteps=" << o.steps << "\ndt=" << w.dt
    << "\nseconds=" << secs << "\nparticle_steps_per_s=" << psteps
    << "\ncontacts_per_particle=" << cpp << "\nwall_contacts=" << c1.wall
    << "\nns_per_contact_step=" << ns_contact << "\nneighbour_builds=" << builds
    << "\nkn_mean=" << kn_mean << "\nks_mean=" << ks_mean
    << "\nblade_triangles=" << (blade ? blade->shape->mesh().num_triangles() : 0)
    << "\nblade_contacts=" << (blade ? blade->contacts : 0)
    << "\ndraft_N=" << (blade ? -blade->force.x() : 0.0)
    << "\ndraft_mean_N=" << draft_sum / std::max(draft_samples, 1) << '\n';
  for (int ph = 0; ph < int(Phase::count); ++ph) {
    std::string name = phase_name(Phase(ph));
    std::replace(name.begin(), name.end(), ' ', '_');
    std::replace(name.begin(), name.end(), '+', '_');
    f << "phase_" << name << '=' << w.timer.seconds[ph] << '\n';
  }
  if (!f) throw std::runtime_error("cannot write " + res);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  if (o.threads > 0) omp_set_num_threads(o.threads);
  ::mkdir(o.out.c_str(), 0755);
  if (!exists(o.out)) {
    std::fprintf(stderr, "bench_bed: cannot create %s\n", o.out.c_str());
    return 1;
  }
  const std::string bed = o.out + "/bed.txt";
  try {
    if (!exists(bed)) {
      if (o.time_only) {
        std::fprintf(stderr, "bench_bed: --time-only needs %s (run --settle-only first)\n",
                     bed.c_str());
        return 1;
      }
      World w;
      setup_world(w);
      const Box b = settle(w, o);
      save_bed(bed, w, b);
      std::printf("wrote %s\n", bed.c_str());
    } else if (!o.time_only) {
      std::printf("reusing %s\n", bed.c_str());
    }
    {
      // The peer's files always follow the bed in use.
      World w;
      const Scene s = load_scene(bed, w, o.blade_triangles);
      if (o.blade_triangles == 0 && w.p.size() != o.particles)
        std::printf("note: %s holds %zu particles (asked for %zu); delete it to rebuild\n",
                    bed.c_str(), w.p.size(), o.particles);
      const double dt = o.dt_factor * w.critical_time_step();
      write_liggghts(o.out, w, s.box, dt, o.steps, contact_stats(w),
                     o.blade_triangles > 0 ? &s.blade : nullptr);
    }
    if (o.settle_only) return 0;
    return time_run(o, bed);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_bed: %s\n", e.what());
    return 1;
  }
}
