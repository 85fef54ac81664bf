// Loading and repairing tool meshes: the same cube as ASCII STL, binary STL, OBJ and PLY
// loads welded (8 vertices, 12 triangles, closed, volume 1 after the mm->m scale); broken
// files written here (flipped, duplicate and zero-area triangles) are repaired with counts;
// unusable files are refused with a message naming the file and the reason.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_load.hpp"

using namespace terron;
namespace fs = std::filesystem;

namespace {

// One directory per process (ctest runs tests in parallel processes), removed at exit.
struct TempDir {
  fs::path path = fs::temp_directory_path() / ("terron_test_mesh_load_" + std::to_string(getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

fs::path temp_dir() {
  static const TempDir dir;
  return dir.path;
}

std::string write_text(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// Facet normals written as real exporters do, so welding depends on assimp stripping them.
std::string ascii_stl(const TriangleMesh& m) {
  std::ostringstream s;
  s.precision(17);
  s << "solid cube\n";
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    const Vec3& a = m.corner(t, 0);
    Vec3 n = (m.corner(t, 1) - a).cross(m.corner(t, 2) - a);
    if (n.norm() > 0) n.normalize();
    s << " facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = m.corner(t, k);
      s << "   vertex " << p.x() << " " << p.y() << " " << p.z() << "\n";
    }
    s << "  endloop\n endfacet\n";
  }
  s << "endsolid cube\n";
  return s.str();
}

std::string binary_stl(const TriangleMesh& m) {
  std::string out(80, ' ');
  auto put = [&out](const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); };
  const auto count = static_cast<std::uint32_t>(m.num_triangles());
  put(&count, 4);
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    const Vec3 n =
        (m.corner(t, 1) - m.corner(t, 0)).cross(m.corner(t, 2) - m.corner(t, 0)).normalized();
    float f[12] = {float(n.x()), float(n.y()), float(n.z())};
    for (int k = 0; k < 3; ++k) {
      for (int a = 0; a < 3; ++a) f[3 + 3 * k + a] = static_cast<float>(m.corner(t, k)[a]);
    }
    put(f, sizeof f);
    const std::uint16_t attr = 0;
    put(&attr, 2);
  }
  return out;
}

std::string obj(const TriangleMesh& m) {
  std::ostringstream s;
  for (const Vec3& p : m.vertices) s << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& t : m.triangles)
    s << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  return s.str();
}

std::string ply(const TriangleMesh& m) {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex " << m.vertices.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << m.num_triangles()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& p : m.vertices) s << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& t : m.triangles) s << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  return s.str();
}

// The unit cube in millimetres, as a CAD export would give it.
TriangleMesh cube_mm() { return make_box_mesh(Vec3(0, 0, 0), Vec3(1000, 1000, 1000)); }

const MeshTransform kMm = MeshTransform::from_euler_deg(0.001, Vec3::Zero(), Vec3::Zero());

void expect_unit_cube(TriangleMesh m) {
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.num_triangles(), 12u);
  const MeshReport r = check_and_repair(m);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.manifold);
  EXPECT_EQ(r.flipped, 0u);
  EXPECT_EQ(r.self_intersections, 0u);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);
  EXPECT_NEAR(r.area, 6.0, 1e-12);
  EXPECT_NEAR((r.bbox_max - Vec3(1, 1, 1)).norm(), 0.0, 1e-15);
}

// The message must name the file and give the specific reason.
void expect_refused(const std::string& path, const std::string& reason) {
  try {
    load_mesh(path, kMm);
    ADD_FAILURE() << "loading " << path << " did not throw";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(fs::path(path).filename().string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(reason), std::string::npos) << "expected '" << reason << "' in: " << msg;
  }
}

}  // namespace

TEST(MeshLoad, AsciiAndBinaryStlOfOneCubeLoadWelded) {
  expect_unit_cube(load_mesh(write_text("cube_ascii.stl", ascii_stl(cube_mm())), kMm));
  expect_unit_cube(load_mesh(write_text("cube_binary.stl", binary_stl(cube_mm())), kMm));
}

TEST(MeshLoad, ObjAndPly) {
  expect_unit_cube(load_mesh(write_text("cube.obj", obj(cube_mm())), kMm));
  expect_unit_cube(load_mesh(write_text("cube.ply", ply(cube_mm())), kMm));
}

TEST(MeshLoad, TransformScalesRotatesThenTranslates) {
  // x then y: Rx(90) takes (0,1,0) to (0,0,1), then Ry(90) takes that to (1,0,0).
  const MeshTransform t = MeshTransform::from_euler_deg(1.0, Vec3(90, 90, 0), Vec3::Zero());
  EXPECT_LE((t.apply(Vec3(0, 1, 0)) - Vec3(1, 0, 0)).norm(), 1e-15);
  // Rz(90) maps (x, y) to (-y, x): the mm cube becomes [-1,0] x [0,1] x [0,1], then shifted.
  const MeshTransform tz = MeshTransform::from_euler_deg(0.001, Vec3(0, 0, 90), Vec3(1, 2, 3));
  TriangleMesh m = load_mesh(write_text("cube_rot.stl", ascii_stl(cube_mm())), tz);
  const Aabb b = m.bounds();
  EXPECT_LE((b.min - Vec3(0, 2, 3)).norm(), 1e-12);
  EXPECT_LE((b.max - Vec3(1, 3, 4)).norm(), 1e-12);
  EXPECT_NEAR(check_and_repair(m).volume, 1.0, 1e-12);  // a rotation keeps it outward
}

TEST(MeshRepair, FlippedFacesAreReorientedAndCounted) {
  TriangleMesh c = cube_mm();
  std::swap(c.triangles[0][1], c.triangles[0][2]);
  std::swap(c.triangles[7][0], c.triangles[7][1]);
  TriangleMesh m = load_mesh(write_text("cube_flipped.stl", ascii_stl(c)), kMm);
  MeshReport r = check_and_repair(m);
  EXPECT_EQ(r.flipped, 2u);
  EXPECT_TRUE(r.closed);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);

  // Inside out: every face reversed, the closed surface is turned outward.
  TriangleMesh inside_out = cube_mm();
  for (auto& t : inside_out.triangles) std::swap(t[1], t[2]);
  m = load_mesh(write_text("cube_inside_out.stl", ascii_stl(inside_out)), kMm);
  r = check_and_repair(m);
  EXPECT_EQ(r.flipped, 12u);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);

  // An open plate has no outside: the majority orientation is kept, the 3 odd ones flipped.
  TriangleMesh plate = make_plate_mesh(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), 10, 10);
  for (int t : {3, 50, 177}) std::swap(plate.triangles[t][0], plate.triangles[t][1]);
  r = check_and_repair(plate);
  EXPECT_EQ(r.flipped, 3u);
  EXPECT_FALSE(r.closed);
  EXPECT_TRUE(std::isnan(r.volume));
  EXPECT_NEAR(r.area, 1.0, 1e-12);
  for (std::size_t t = 0; t < plate.num_triangles(); ++t) {
    const Vec3 n =
        (plate.corner(t, 1) - plate.corner(t, 0)).cross(plate.corner(t, 2) - plate.corner(t, 0));
    EXPECT_GT(n.z(), 0.0) << "triangle " << t;
  }
}

TEST(MeshRepair, DuplicateTrianglesAreRemovedAndCounted) {
  TriangleMesh c = cube_mm();
  c.triangles.push_back(c.triangles[2]);                                             // same
  c.triangles.push_back({c.triangles[7][2], c.triangles[7][1], c.triangles[7][0]});  // reversed
  c.triangles.push_back({c.triangles[9][1], c.triangles[9][2], c.triangles[9][0]});  // rotated
  TriangleMesh m = load_mesh(write_text("cube_duplicates.stl", ascii_stl(c)), kMm);
  EXPECT_EQ(m.num_triangles(), 15u);
  const MeshReport r = check_and_repair(m);
  EXPECT_EQ(r.triangles_in, 15u);
  EXPECT_EQ(r.duplicates_removed, 3u);
  EXPECT_EQ(m.num_triangles(), 12u);
  EXPECT_TRUE(r.closed);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);
}

TEST(MeshRepair, ZeroAreaTrianglesAreRemovedAndCounted) {
  TriangleMesh c = cube_mm();
  c.triangles.push_back({0, 0, 1});  // repeated vertex
  c.vertices.emplace_back(500, 0, 0);
  c.triangles.push_back({0, 8, 1});  // three distinct collinear points on the edge 0-1
  TriangleMesh m = load_mesh(write_text("cube_zero_area.obj", obj(c)), kMm);
  const MeshReport r = check_and_repair(m);
  EXPECT_EQ(r.degenerate_removed, 2u);
  EXPECT_EQ(r.unused_vertices_removed, 1u);
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.num_triangles(), 12u);
  EXPECT_TRUE(r.closed);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);
  const std::string s = r.summary();
  EXPECT_NE(s.find("14 triangles read"), std::string::npos) << s;
  EXPECT_NE(s.find("2 degenerate"), std::string::npos) << s;
  EXPECT_NE(s.find("closed"), std::string::npos) << s;
}

TEST(MeshRepair, UnweldedCubeIsWelded) {
  // Every triangle with its own three vertices, as a mesh built in code might come.
  const TriangleMesh welded = make_box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  TriangleMesh m;
  for (const auto& t : welded.triangles) {
    const Index base = static_cast<Index>(m.vertices.size());
    for (Index v : t) m.vertices.push_back(welded.vertices[v]);
    m.triangles.push_back({base, base + 1, base + 2});
  }
  const MeshReport r = check_and_repair(m);
  EXPECT_EQ(r.vertices_merged, 36u - 8u);
  EXPECT_EQ(r.unused_vertices_removed, 0u);
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_TRUE(r.closed);
  EXPECT_NEAR(r.volume, 1.0, 1e-15);
}

TEST(MeshRepair, SelfIntersectionsAreCounted) {
  // Two triangles piercing each other, plus one far away: exactly one intersecting pair.
  TriangleMesh m;
  m.vertices = {{0, 0, 0},       {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, -0.5}, {0.3, 0.2, 0.5},
                {0.2, 0.3, 0.5}, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}};
  m.triangles = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}};
  const MeshReport r = check_and_repair(m);
  EXPECT_EQ(r.self_intersections, 1u);
  EXPECT_FALSE(r.closed);
  TriangleMesh cube = make_box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  EXPECT_EQ(check_and_repair(cube).self_intersections, 0u);
}

TEST(MeshLoad, NonFiniteVertexIsRefusedNamingTheVertex) {
  std::string stl = ascii_stl(cube_mm());
  const std::string target = "vertex 1000 0 0";  // corner 1 of the cube
  const auto pos = stl.find(target);
  ASSERT_NE(pos, std::string::npos);
  stl.replace(pos, target.size(), "vertex 1000 nan 0");
  expect_refused(write_text("cube_nan.stl", stl), "is not finite");
  expect_refused(write_text("cube_nan2.stl", stl), "(1000, nan, 0)");

  std::string o = obj(cube_mm());
  o.replace(o.find("v 0 1000 1000"), 13, "v 0 inf 1000");
  expect_refused(write_text("cube_inf.obj", o), "is not finite: (0, inf, 1000)");
}

TEST(MeshLoad, UnusableFilesAreRefusedWithTheReason) {
  expect_refused(write_text("empty.stl", ""), "the file is empty");
  expect_refused(write_text("notes.txt", "These are my notes, not a mesh.\n"),
                 "not a readable mesh");
  expect_refused(write_text("garbage.stl", "These are my notes, not a mesh.\n"),
                 "not a readable mesh");
  expect_refused((temp_dir() / "no_such_tool.stl").string(), "file not found");
  expect_refused(write_text("points_only.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n"),
                 "no triangles");
  expect_refused(write_text("no_facets.stl", "solid empty\nendsolid empty\n"), "no triangles");
}
