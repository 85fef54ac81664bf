// Candidate search: the grid and FCL searches return exactly the brute-force set (all
// triangles within distance r, by the exact point-triangle distance) over random spheres,
// on a fine plate, a box and a soup of random triangles, and for a moved (posed) mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/mesh_contact.hpp"
#include "geometry/mesh_search.hpp"

using namespace terron;

namespace {

TriangleMesh random_soup(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0.0, 1.0), size(0.001, 0.2);
  std::normal_distribution<double> dir(0.0, 1.0);
  TriangleMesh m;
  for (int t = 0; t < n; ++t) {
    const Vec3 c(pos(rng), pos(rng), pos(rng));
    for (int k = 0; k < 3; ++k)
      m.vertices.push_back(c + size(rng) * Vec3(dir(rng), dir(rng), dir(rng)));
    m.triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
  }
  return m;
}

TriangleMesh tilted_fine_plate() {
  // 20,000 triangles, 0.2 m x 0.1 m, tilted 30 degrees about x (like a blade).
  const double a = M_PI / 6;
  return make_plate_mesh(Vec3(0.01, 0.02, 0.03), Vec3(0.2, 0, 0),
                         Vec3(0, 0.1 * std::cos(a), 0.1 * std::sin(a)), 100, 100);
}

// Random spheres around the mesh's bounding box, radii from 0 to max_r.
void expect_same_as_brute_force(const TriangleMesh& mesh, double hint, double max_r, int n,
                                unsigned seed) {
  const BruteForceMeshSearch brute(mesh);
  const GridMeshSearch grid(mesh, hint);
  const FclMeshSearch fcl(mesh);
  const Aabb box = mesh.bounds();
  const Vec3 pad = Vec3::Constant(max_r);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t total = 0, nonempty = 0;
  for (int i = 0; i < n; ++i) {
    // Half anywhere around the mesh, half near a random point of a random triangle.
    const Vec3 lo = box.min - pad, ext = box.max - box.min + 2 * pad;
    Vec3 c = lo + Vec3(u(rng) * ext.x(), u(rng) * ext.y(), u(rng) * ext.z());
    if (i % 2) {
      const std::size_t t = std::min(mesh.num_triangles() - 1,
                                     static_cast<std::size_t>(u(rng) * mesh.num_triangles()));
      const double a = u(rng), b = u(rng) * (1 - a);
      c = mesh.corner(t, 0) + a * (mesh.corner(t, 1) - mesh.corner(t, 0)) +
          b * (mesh.corner(t, 2) - mesh.corner(t, 0)) +
          max_r * Vec3(2 * u(rng) - 1, 2 * u(rng) - 1, 2 * u(rng) - 1);
    }
    const double r = u(rng) * max_r;
    const auto ref = brute.candidates(c, r);
    ASSERT_EQ(grid.candidates(c, r), ref) << "grid, centre " << c.transpose() << " r " << r;
    ASSERT_EQ(fcl.candidates(c, r), ref) << "fcl, centre " << c.transpose() << " r " << r;
    total += ref.size();
    nonempty += !ref.empty();
  }
  // The comparison is only meaningful if many queries find something.
  EXPECT_GT(nonempty, static_cast<std::size_t>(n / 4));
  EXPECT_GT(total, static_cast<std::size_t>(n));
}

}  // namespace

TEST(MeshSearch, FinePlateMatchesBruteForce) {
  // Query radii up to 4x the grid's hint, and a plate thin in one axis.
  expect_same_as_brute_force(tilted_fine_plate(), 1.75e-3, 7e-3, 3000, 1);
}

TEST(MeshSearch, BoxMatchesBruteForce) {
  expect_same_as_brute_force(make_box_mesh(Vec3(-1, 0, 2), Vec3(0.5, 0.2, 3)), 0.05, 0.6, 3000, 2);
}

TEST(MeshSearch, RandomSoupMatchesBruteForce) {
  // Overlapping triangles of very different sizes: many share cells, many span several.
  expect_same_as_brute_force(random_soup(3000, 5), 0.01, 0.1, 3000, 3);
}

TEST(MeshSearch, EmptyFarAwayAndNaN) {
  const TriangleMesh m = make_box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  const GridMeshSearch grid(m, 0.1);
  const FclMeshSearch fcl(m);
  EXPECT_TRUE(grid.candidates(Vec3(5, 5, 5), 0.5).empty());
  EXPECT_TRUE(fcl.candidates(Vec3(5, 5, 5), 0.5).empty());
  const double nan = std::nan("");
  EXPECT_TRUE(grid.candidates(Vec3(nan, 0.5, 0.5), 0.5).empty());
  // Distance exactly r counts (<= r): the face x = 1 from (1.5, 0.5, 0.5) with r = 0.5.
  EXPECT_EQ(grid.candidates(Vec3(1.5, 0.5, 0.5), 0.5).size(), 2u);
  EXPECT_EQ(fcl.candidates(Vec3(1.5, 0.5, 0.5), 0.5).size(), 2u);
}

TEST(MeshSearch, MovedMeshIsQueriedInItsBodyFrame) {
  // Build once in the body frame; after a rigid motion the body-frame query must give the
  // brute-force set of the mesh moved into the world.
  const TriangleMesh body = tilted_fine_plate();
  const GridMeshSearch grid(body, 1.75e-3);
  const FclMeshSearch fcl(body);
  RigidPose pose;
  pose.R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  pose.t = Vec3(0.3, -0.2, 0.1);
  TriangleMesh world = body;
  for (Vec3& p : world.vertices) p = pose.to_world(p);
  const BruteForceMeshSearch brute(world);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0), h(-3e-3, 3e-3);
  int nonempty = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 on_plate = body.vertices[0] + u(rng) * Vec3(0.2, 0, 0) +
                          u(rng) * (body.vertices.back() - body.vertices[100]) +
                          Vec3(h(rng), h(rng), h(rng));
    const Vec3 c = pose.to_world(on_plate);
    const double r = 1.75e-3;
    const auto ref = brute.candidates(c, r);
    std::vector<Index> g, f;
    grid.candidates_world(pose, c, r, g);
    fcl.candidates_world(pose, c, r, f);
    ASSERT_EQ(g, ref) << "query " << i;
    ASSERT_EQ(f, ref) << "query " << i;
    nonempty += !ref.empty();
  }
  EXPECT_GT(nonempty, 1000);
}

TEST(MeshSearch, GridCellSizeFollowsHint) {
  const TriangleMesh plate = tilted_fine_plate();  // cells 2 mm x 1 mm: mean extent ~1.5 mm
  EXPECT_NEAR(GridMeshSearch(plate, 1.75e-3).cell_size(), 3.5e-3, 1e-15);
  EXPECT_GT(GridMeshSearch(plate, 0.0).cell_size(), 1e-3);
  EXPECT_LT(GridMeshSearch(plate, 0.0).cell_size(), 2.1e-3);
  // Memory stays bounded for a tiny hint on a huge, coarse mesh.
  const GridMeshSearch coarse(make_box_mesh(Vec3(0, 0, 0), Vec3(1e3, 1e3, 1e3)), 1e-6);
  const auto d = coarse.dims();
  EXPECT_LE(double(d[0]) * d[1] * d[2], 8.0 * 12 + 1024);
}
