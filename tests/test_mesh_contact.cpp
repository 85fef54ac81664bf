// Sphere-triangle-mesh contact: closest-point regions on hand-worked triangles, one contact
// per sphere on a finely cut plate (equal to the 2-triangle plate to 1e-12), and edge, vertex
// and concave-corner contacts on a box against hand-computed geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "geometry/mesh_contact.hpp"
#include "geometry/mesh_search.hpp"

using namespace terron;

namespace {

void expect_vec_near(const Vec3& a, const Vec3& b, double tol) {
  EXPECT_LE((a - b).norm(), tol) << "got (" << a.transpose() << ") expected (" << b.transpose()
                                 << ")";
}

const Vec3 kA(0, 0, 0), kB(1, 0, 0), kC(0, 1, 0);

}  // namespace

TEST(ClosestPoint, RegionsOfRightTriangle) {
  struct Case {
    Vec3 p, q;
    FeatureType type;
    int k;
  };
  // Hand-worked: the projection (x, y, 0) against the triangle x >= 0, y >= 0, x + y <= 1.
  const Case cases[] = {
      {{0.25, 0.25, 1}, {0.25, 0.25, 0}, FeatureType::kFace, 0},
      {{0.5, -1, 0.3}, {0.5, 0, 0}, FeatureType::kEdge, 0},  // below AB
      {{1, 1, -2}, {0.5, 0.5, 0}, FeatureType::kEdge, 1},    // beyond BC, foot at its middle
      {{-1, 0.5, 2}, {0, 0.5, 0}, FeatureType::kEdge, 2},    // left of CA
      {{-1, -1, 0.5}, {0, 0, 0}, FeatureType::kVertex, 0},
      {{2, -0.5, 0}, {1, 0, 0}, FeatureType::kVertex, 1},  // (p-B).AB > 0, (p-B).BC < 0
      {{-0.5, 2, 1}, {0, 1, 0}, FeatureType::kVertex, 2},
  };
  for (const Case& c : cases) {
    const ClosestPoint cp = closest_point_on_triangle(c.p, kA, kB, kC);
    expect_vec_near(cp.point, c.q, 1e-15);
    EXPECT_EQ(cp.region.type, c.type) << "p = " << c.p.transpose();
    EXPECT_EQ(cp.region.k, c.k) << "p = " << c.p.transpose();
  }
}

TEST(ClosestPoint, TiltedTriangle) {
  // Triangle on the plane x + y + z = 1; barycentric coordinates are (x, y, z) themselves.
  const Vec3 a(1, 0, 0), b(0, 1, 0), c(0, 0, 1);
  ClosestPoint cp = closest_point_on_triangle(Vec3(1, 1, 1), a, b, c);
  EXPECT_EQ(cp.region.type, FeatureType::kFace);
  expect_vec_near(cp.point, Vec3::Constant(1.0 / 3.0), 1e-15);
  // (1, 1, -1) lies in the plane with z-coordinate -1: foot on AB at t = 1/2.
  cp = closest_point_on_triangle(Vec3(1, 1, -1), a, b, c);
  EXPECT_EQ(cp.region.type, FeatureType::kEdge);
  EXPECT_EQ(cp.region.k, 0);
  expect_vec_near(cp.point, Vec3(0.5, 0.5, 0), 1e-15);
  cp = closest_point_on_triangle(Vec3(3, 0, 0), a, b, c);
  EXPECT_EQ(cp.region.type, FeatureType::kVertex);
  EXPECT_EQ(cp.region.k, 0);
}

TEST(ClosestPoint, MatchesDenseSampling) {
  // Against the minimum over a 300 x 300 barycentric sample of the triangle: the exact answer
  // is never farther than the sample, and never nearer by more than the sample spacing.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  const Vec3 a(0.1, -0.2, 0.3), b(1.2, 0.1, -0.1), c(0.3, 0.9, 0.5);
  const int n = 300;
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const ClosestPoint cp = closest_point_on_triangle(p, a, b, c);
    double best = 1e300;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const Vec3 s = a + (double(i) / n) * (b - a) + (double(j) / n) * (c - a);
        best = std::min(best, (p - s).norm());
      }
    }
    const double d = (p - cp.point).norm();
    EXPECT_LE(d, best + 1e-12);
    EXPECT_GE(d, best - 1.5 * (b - a).norm() / n);
    // The returned region matches where the point lies.
    const Vec3 n3 = (b - a).cross(c - a);
    const double wa = (b - cp.point).cross(c - cp.point).dot(n3) / n3.squaredNorm();
    const double wb = (c - cp.point).cross(a - cp.point).dot(n3) / n3.squaredNorm();
    const double wc = 1.0 - wa - wb;
    const int zeros = (std::abs(wa) < 1e-12) + (std::abs(wb) < 1e-12) + (std::abs(wc) < 1e-12);
    const int expected_zeros = cp.region.type == FeatureType::kFace   ? 0
                               : cp.region.type == FeatureType::kEdge ? 1
                                                                      : 2;
    EXPECT_EQ(zeros, expected_zeros);
  }
}

TEST(ClosestPoint, DegenerateTriangleFallsBackToSides) {
  const ClosestPoint cp =
      closest_point_on_triangle(Vec3(0.5, 1, 0), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0));
  expect_vec_near(cp.point, Vec3(0.5, 0, 0), 1e-15);
  EXPECT_TRUE(cp.point.allFinite());
}

namespace {

constexpr double kR = 1.25e-3, kMargin = 0.5e-3;
const Vec3 kOrigin(0, 0, 0), kU(0.2, 0, 0), kV(0, 0.1, 0);

struct Plate {
  TriangleMesh mesh;
  MeshTopology topo;
  GridMeshSearch search;
  Plate(int nu, int nv, const Vec3& u = kU, const Vec3& v = kV)
      : mesh(make_plate_mesh(kOrigin, u, v, nu, nv)), topo(mesh), search(mesh, kR + kMargin) {}
  std::vector<MeshContact> contacts(const Vec3& c, double r = kR) const {
    return sphere_mesh_contacts(mesh, topo, c, r, search.candidates(c, r + kMargin));
  }
};

const Plate& coarse() {
  static const Plate p(1, 1);
  return p;
}
const Plate& fine() {
  static const Plate p(100, 100);  // 20,000 triangles of 2 mm x 1 mm
  return p;
}

// The same plate turned about an oblique axis, so no coordinate is exact any more.
const Mat3 kTilt = Eigen::AngleAxisd(0.6, Vec3(1, -2, 0.5).normalized()).toRotationMatrix();

}  // namespace

TEST(PlateContact, FinePlateGivesTheSameSingleContactAsTwoTriangles) {
  ASSERT_EQ(coarse().mesh.num_triangles(), 2u);
  ASSERT_EQ(fine().mesh.num_triangles(), 20000u);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(0.005, 0.195), uy(0.005, 0.095), uz(-0.95, 0.95);
  int touching_several = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 c(ux(rng), uy(rng), uz(rng) * kR);
    const auto a = coarse().contacts(c);
    const auto b = fine().contacts(c);
    ASSERT_EQ(a.size(), 1u) << "centre " << c.transpose();
    ASSERT_EQ(b.size(), 1u) << "centre " << c.transpose();
    EXPECT_NEAR(a[0].overlap, b[0].overlap, 1e-12);
    EXPECT_NEAR(b[0].overlap, kR - std::abs(c.z()), 1e-15);
    expect_vec_near(a[0].normal, b[0].normal, 1e-12);
    expect_vec_near(b[0].normal, Vec3(0, 0, c.z() > 0 ? 1 : -1), 1e-15);  // two-sided
    expect_vec_near(a[0].point, b[0].point, 1e-12);
    touching_several += fine().search.candidates(c, kR).size() > 1;
  }
  EXPECT_GT(touching_several, 1000);  // the test exercises the ownership rule
}

TEST(PlateContact, TiltedFinePlateGivesTheSameSingleContactAsTwoTriangles) {
  const Plate a(1, 1, kTilt * kU, kTilt * kV), b(100, 100, kTilt * kU, kTilt * kV);
  const Vec3 n = (kTilt * kU).cross(kTilt * kV).normalized();
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> us(0.03, 0.97), uz(-0.95, 0.95);
  for (int trial = 0; trial < 2000; ++trial) {
    const double h = uz(rng) * kR;
    const Vec3 c = us(rng) * (kTilt * kU) + us(rng) * (kTilt * kV) + h * n;
    const auto ka = a.contacts(c), kb = b.contacts(c);
    ASSERT_EQ(ka.size(), 1u) << "centre " << c.transpose();
    ASSERT_EQ(kb.size(), 1u) << "centre " << c.transpose();
    EXPECT_NEAR(ka[0].overlap, kb[0].overlap, 1e-12);
    EXPECT_NEAR(kb[0].overlap, kR - std::abs(h), 1e-12);
    expect_vec_near(ka[0].normal, kb[0].normal, 1e-12);
    expect_vec_near(kb[0].normal, h > 0 ? n : Vec3(-n), 1e-12);
    expect_vec_near(ka[0].point, kb[0].point, 1e-12);
  }
}

TEST(PlateContact, SlidingAcrossEdgesAndVerticesGivesExactlyOneContact) {
  // Centres exactly above vertices, edge midpoints (grid and diagonal edges) and cell
  // interiors of the 2 mm x 1 mm cells, then a fine oblique path; both sides of the plate.
  const double hx = 0.002, hy = 0.001;
  std::vector<Vec3> centres;
  for (int i = 10; i < 20; ++i) {
    for (int j = 10; j < 20; ++j) {
      for (double fx : {0.0, 0.5, 0.25, 1.0 / 3.0}) {
        for (double fy : {0.0, 0.5, 0.75, 2.0 / 3.0})
          centres.emplace_back((i + fx) * hx, (j + fy) * hy, 0);
      }
    }
  }
  for (int s = 0; s <= 20000; ++s)
    centres.emplace_back(0.01 + 0.15 * s / 20000.0, 0.02 + 0.05 * s / 20000.0, 0);
  const std::uint64_t patch = fine().contacts(Vec3(0.1, 0.05, 0.5 * kR))[0].patch_key;
  for (double z : {0.8 * kR, -0.3 * kR}) {
    for (Vec3 c : centres) {
      c.z() = z;
      const auto k = fine().contacts(c);
      ASSERT_EQ(k.size(), 1u) << "centre " << c.transpose();
      EXPECT_NEAR(k[0].overlap, kR - std::abs(z), 1e-15);
      // Above an edge or vertex the normal is (c - q)/|c - q|, so the rounding of q
      // (~1e-17 m) divided by the 0.4-1 mm distance shows up at ~1e-14.
      expect_vec_near(k[0].normal, Vec3(0, 0, z > 0 ? 1 : -1), 1e-12);
      EXPECT_EQ(k[0].patch_key, patch) << "patch key changed at " << c.transpose();
    }
  }
}

TEST(PlateContact, RimEdgeAndCornerBeyondThePlate) {
  // Beyond the rim y = 0: nearest point (x, 0, 0), distance sqrt(0.5^2 + 0.4^2) mm.
  for (const Plate* p : {&coarse(), &fine()}) {
    const Vec3 c(0.0503, -0.5e-3, 0.4e-3);
    auto k = p->contacts(c);
    ASSERT_EQ(k.size(), 1u);
    EXPECT_EQ(k[0].type, FeatureType::kEdge);
    EXPECT_NEAR(k[0].overlap, kR - std::hypot(0.5e-3, 0.4e-3), 1e-15);
    expect_vec_near(k[0].normal, Vec3(0, -0.5, 0.4) / std::hypot(0.5, 0.4), 1e-12);
    // Beyond the corner (0.2, 0.1): a vertex contact.
    const Vec3 d(0.2 + 0.3e-3, 0.1 + 0.4e-3, -0.6e-3);
    k = p->contacts(d);
    ASSERT_EQ(k.size(), 1u);
    EXPECT_EQ(k[0].type, FeatureType::kVertex);
    EXPECT_NEAR(k[0].overlap, kR - (d - Vec3(0.2, 0.1, 0)).norm(), 1e-15);
    expect_vec_near(k[0].point, Vec3(0.2, 0.1, 0), 1e-15);
  }
}

TEST(PlateContact, ResultDoesNotDependOnCandidateOrder) {
  const Vec3 c(0.02, 0.03, 0.5 * kR);  // exactly above a vertex: many triangles touched
  std::vector<Index> cand = fine().search.candidates(c, kR + kMargin);
  ASSERT_GT(cand.size(), 6u);
  const auto ref = sphere_mesh_contacts(fine().mesh, fine().topo, c, kR, cand);
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) {
    std::shuffle(cand.begin(), cand.end(), rng);
    const auto k = sphere_mesh_contacts(fine().mesh, fine().topo, c, kR, cand);
    ASSERT_EQ(k.size(), 1u);
    EXPECT_EQ(k[0].triangle, ref[0].triangle);
    EXPECT_EQ(k[0].feature_key, ref[0].feature_key);
  }
}

namespace {

struct Box {
  TriangleMesh mesh = make_box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  MeshTopology topo{mesh};
  std::vector<MeshContact> contacts(const Vec3& c, double r) const {
    std::vector<Index> all(mesh.num_triangles());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<Index>(i);
    return sphere_mesh_contacts(mesh, topo, c, r, all);
  }
};

}  // namespace

TEST(BoxContact, EdgeAt45Degrees) {
  const Box box;
  EXPECT_EQ(box.topo.num_patches(), 6u);  // the face diagonals are not creases
  const double s = 0.2 / std::sqrt(2.0);  // centre 0.2 from the edge x = y = 1
  for (double z : {0.5, 0.1, 0.9}) {
    const auto k = box.contacts(Vec3(1 + s, 1 + s, z), 0.25);
    ASSERT_EQ(k.size(), 1u);
    EXPECT_EQ(k[0].type, FeatureType::kEdge);
    EXPECT_NEAR(k[0].overlap, 0.05, 1e-15);
    expect_vec_near(k[0].normal, Vec3(1, 1, 0) / std::sqrt(2.0), 1e-15);
    expect_vec_near(k[0].point, Vec3(1, 1, z), 1e-15);
  }
  // Off the bisector: normal (0.1, 0.2, 0)/|.|, overlap r - sqrt(0.05).
  const auto k = box.contacts(Vec3(1.1, 1.2, 0.3), 0.25);
  ASSERT_EQ(k.size(), 1u);
  EXPECT_NEAR(k[0].overlap, 0.25 - std::sqrt(0.05), 1e-15);
  expect_vec_near(k[0].normal, Vec3(1, 2, 0) / std::sqrt(5.0), 1e-15);
}

TEST(BoxContact, CornerVertex) {
  const Box box;
  const Vec3 dir = Vec3(1, 1, 1) / std::sqrt(3.0);
  const auto k = box.contacts(Vec3(1, 1, 1) + 0.2 * dir, 0.25);
  ASSERT_EQ(k.size(), 1u);  // the corner is shared by 3 faces and 4 or more triangles
  EXPECT_EQ(k[0].type, FeatureType::kVertex);
  EXPECT_NEAR(k[0].overlap, 0.05, 1e-15);
  expect_vec_near(k[0].normal, dir, 1e-15);
  expect_vec_near(k[0].point, Vec3(1, 1, 1), 1e-15);
  EXPECT_EQ(feature_key_type(k[0].feature_key), FeatureType::kVertex);
  EXPECT_EQ(k[0].patch_key, k[0].feature_key);  // a corner is its own patch
}

TEST(BoxContact, FaceNearAnEdgeOwnsTheContact) {
  // Above the face y = 1, 0.05 from the edge x = 1: the x = 1 face's nearest point is on the
  // edge (0.112 away) but the y = 1 face has a nearer point, so only the face contact stays.
  const Box box;
  const auto k = box.contacts(Vec3(0.95, 1.1, 0.5), 0.25);
  ASSERT_EQ(k.size(), 1u);
  EXPECT_EQ(k[0].type, FeatureType::kFace);
  EXPECT_NEAR(k[0].overlap, 0.15, 1e-15);
  expect_vec_near(k[0].normal, Vec3(0, 1, 0), 1e-15);
}

TEST(BoxContact, InsideConcaveCornerTouchesTwoPatches) {
  const Box box;  // seen from inside, the edge x = y = 1 is concave
  const auto k = box.contacts(Vec3(0.9, 0.85, 0.5), 0.2);
  ASSERT_EQ(k.size(), 2u);
  const MeshContact& kx = std::abs(k[0].normal.x()) > 0.5 ? k[0] : k[1];
  const MeshContact& ky = std::abs(k[0].normal.x()) > 0.5 ? k[1] : k[0];
  EXPECT_NEAR(kx.overlap, 0.1, 1e-15);
  EXPECT_NEAR(ky.overlap, 0.05, 1e-15);
  expect_vec_near(kx.normal, Vec3(-1, 0, 0), 1e-15);
  expect_vec_near(ky.normal, Vec3(0, -1, 0), 1e-15);
  EXPECT_NE(kx.patch_key, ky.patch_key);
}

TEST(BoxContact, NoContactWhenNotTouching) {
  const Box box;
  EXPECT_TRUE(box.contacts(Vec3(1.3, 0.5, 0.5), 0.25).empty());
  EXPECT_TRUE(box.contacts(Vec3(1.25, 0.5, 0.5), 0.25).empty());  // overlap exactly 0
}

TEST(RigidMotion, PointVelocityAndWorldContact) {
  // v = v0 + w x (p - p_ref) = (1,2,3) + (0,0,2) x (0,1,0) = (1,2,3) + (-2,0,0).
  expect_vec_near(rigid_point_velocity(Vec3(1, 2, 3), Vec3(0, 0, 2), Vec3(1, 0, 0), Vec3(1, 1, 0)),
                  Vec3(-1, 2, 3), 1e-15);
  // A box turned 90 degrees about z and shifted: query in body frame, map the contact out.
  const Box box;
  RigidPose pose;
  pose.R << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  pose.t = Vec3(5, 0, 0);
  const Vec3 c_world(5 - 0.5, 1.1, 0.5);  // body (1.1, 0.5, 0.5): off the face x = 1
  const auto k = box.contacts(pose.to_body(c_world), 0.25);
  ASSERT_EQ(k.size(), 1u);
  const MeshContact w = to_world(k[0], pose);
  expect_vec_near(w.point, Vec3(4.5, 1.0, 0.5), 1e-15);
  expect_vec_near(w.normal, Vec3(0, 1, 0), 1e-15);
  EXPECT_NEAR(w.overlap, 0.15, 1e-15);
}
