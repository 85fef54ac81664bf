// Reads Terron's hand-written VTK files back with VTK's own reader and XML parser: if VTK
// accepts them and every value survives bit for bit, ParaView (built on the same readers) will.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLPolyDataReader.h>

#include <Eigen/Geometry>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/vtk_surfaces.hpp"
#include "io/vtk_writer.hpp"

namespace terron {
namespace {
namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("terron_vtk_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

// Owns what a ParticleFrame views. Values include the doubles a text round trip or a conversion
// would most likely damage (signed zero, subnormals, extremes, NaN, infinities).
struct Particles {
  std::vector<std::uint32_t> id;
  std::vector<Vec3> position, velocity, angular_velocity, force;
  std::vector<double> radius;
  std::vector<std::int32_t> coordination, intact_bonds;

  Particles(std::size_t n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> box(-2.0, 2.0), size(1e-3, 5e-3), wide(-1e3, 1e3);
    auto vec = [&](auto& dist) { return Vec3(dist(rng), dist(rng), dist(rng)); };
    for (std::size_t i = 0; i < n; ++i) {
      id.push_back(static_cast<std::uint32_t>(rng()));
      position.push_back(vec(box));
      radius.push_back(size(rng));
      velocity.push_back(vec(wide));
      angular_velocity.push_back(vec(wide));
      force.push_back(vec(wide));
      coordination.push_back(static_cast<std::int32_t>(rng() % 13));
      intact_bonds.push_back(static_cast<std::int32_t>(rng() % 7));
    }
    if (n >= 4) {
      using L = std::numeric_limits<double>;
      id[0] = 0xFFFFFFFFu;
      coordination[1] = std::numeric_limits<std::int32_t>::min();
      intact_bonds[2] = -1;
      velocity[0] = Vec3(-0.0, L::denorm_min(), L::max());
      velocity[1] = Vec3(L::lowest(), L::quiet_NaN(), L::infinity());
      force[2] = Vec3(-L::infinity(), L::min(), -L::denorm_min());
      radius[3] = 0.1;  // not exactly representable
    }
  }

  ParticleFrame view() const {
    ParticleFrame f;
    f.n = id.size();
    f.id = id.data();
    f.position = position.data();
    f.radius = radius.data();
    f.velocity = velocity.data();
    f.angular_velocity = angular_velocity.data();
    f.force = force.data();
    f.coordination = coordination.data();
    f.intact_bonds = intact_bonds.data();
    return f;
  }
};

vtkSmartPointer<vtkPolyData> read_vtp(const fs::path& path) {
  std::string errors;
  vtkNew<vtkCallbackCommand> on_error;
  on_error->SetClientData(&errors);
  on_error->SetCallback([](vtkObject*, unsigned long, void* client, void* call) {
    *static_cast<std::string*>(client) += static_cast<const char*>(call);
  });
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->AddObserver(vtkCommand::ErrorEvent, on_error);
  reader->AddObserver(vtkCommand::WarningEvent, on_error);
  reader->SetFileName(path.c_str());
  reader->Update();
  EXPECT_EQ(errors, "") << path;
  vtkSmartPointer<vtkPolyData> out = reader->GetOutput();
  return out;
}

// Compares raw bytes, so NaN == NaN and -0.0 != 0.0: the file must hold exactly our bits.
template <typename T>
void expect_array(vtkDataArray* array, int vtk_type, int components, const T* expected,
                  std::size_t n, const std::string& what) {
  ASSERT_NE(array, nullptr) << what;
  EXPECT_EQ(array->GetDataType(), vtk_type) << what;
  ASSERT_EQ(array->GetNumberOfComponents(), components) << what;
  ASSERT_EQ(static_cast<std::size_t>(array->GetNumberOfTuples()), n) << what;
  if (n == 0) return;
  const auto* got = static_cast<const unsigned char*>(array->GetVoidPointer(0));
  const auto* want = reinterpret_cast<const unsigned char*>(expected);
  const std::size_t value_bytes = sizeof(T) / (sizeof(T) == sizeof(Vec3) ? 3 : 1);
  for (std::size_t v = 0; v < n * sizeof(T) / value_bytes; ++v) {
    ASSERT_EQ(std::memcmp(got + v * value_bytes, want + v * value_bytes, value_bytes), 0)
        << what << ": value " << v << " differs";
  }
}

void check_particles(const fs::path& path, const Particles& p) {
  SCOPED_TRACE(path.string());
  vtkSmartPointer<vtkPolyData> data = read_vtp(path);
  const std::size_t n = p.id.size();
  ASSERT_EQ(static_cast<std::size_t>(data->GetNumberOfPoints()), n);
  ASSERT_EQ(static_cast<std::size_t>(data->GetNumberOfVerts()), n);
  EXPECT_EQ(data->GetNumberOfPolys(), 0);
  EXPECT_EQ(data->GetNumberOfLines(), 0);
  if (n > 0) {
    expect_array(data->GetPoints()->GetData(), VTK_DOUBLE, 3, p.position.data(), n, "Points");
  }
  vtkCellArray* verts = data->GetVerts();
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(n); ++i) {
    vtkIdType count = 0;
    const vtkIdType* ids = nullptr;
    verts->GetCellAtId(i, count, ids);
    ASSERT_EQ(count, 1) << "vertex cell " << i;
    ASSERT_EQ(ids[0], i) << "vertex cell " << i;
  }
  vtkPointData* pd = data->GetPointData();
  EXPECT_EQ(pd->GetNumberOfArrays(), 7);
  expect_array(pd->GetArray("id"), VTK_UNSIGNED_INT, 1, p.id.data(), n, "id");
  expect_array(pd->GetArray("radius"), VTK_DOUBLE, 1, p.radius.data(), n, "radius");
  expect_array(pd->GetArray("velocity"), VTK_DOUBLE, 3, p.velocity.data(), n, "velocity");
  expect_array(pd->GetArray("angular_velocity"), VTK_DOUBLE, 3, p.angular_velocity.data(), n,
               "angular_velocity");
  expect_array(pd->GetArray("force"), VTK_DOUBLE, 3, p.force.data(), n, "force");
  expect_array(pd->GetArray("coordination"), VTK_INT, 1, p.coordination.data(), n, "coordination");
  expect_array(pd->GetArray("intact_bonds"), VTK_INT, 1, p.intact_bonds.data(), n, "intact_bonds");
}

void check_surface(const fs::path& path, const SurfaceFrame& s) {
  SCOPED_TRACE(path.string());
  vtkSmartPointer<vtkPolyData> data = read_vtp(path);
  const std::size_t nt = s.triangles.size();
  ASSERT_EQ(static_cast<std::size_t>(data->GetNumberOfPoints()), s.vertices.size());
  ASSERT_EQ(static_cast<std::size_t>(data->GetNumberOfPolys()), nt);
  EXPECT_EQ(data->GetNumberOfVerts(), 0);
  expect_array(data->GetPoints()->GetData(), VTK_DOUBLE, 3, s.vertices.data(), s.vertices.size(),
               "Points");
  vtkCellArray* polys = data->GetPolys();
  for (std::size_t t = 0; t < nt; ++t) {
    vtkIdType count = 0;
    const vtkIdType* ids = nullptr;
    polys->GetCellAtId(static_cast<vtkIdType>(t), count, ids);
    ASSERT_EQ(count, 3) << "triangle " << t;
    for (int k = 0; k < 3; ++k) ASSERT_EQ(ids[k], s.triangles[t][k]) << "triangle " << t;
  }
  expect_array(data->GetFieldData()->GetArray("force"), VTK_DOUBLE, 3, &s.force, 1, "field force");
  const std::vector<Vec3> per_cell(nt, s.force);
  expect_array(data->GetCellData()->GetArray("force"), VTK_DOUBLE, 3, per_cell.data(), nt,
               "cell force");
}

struct PvdEntry {
  double time;
  int part;
  std::string name, file;
};

std::vector<PvdEntry> read_pvd(const fs::path& path) {
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(path.c_str());
  EXPECT_EQ(parser->Parse(), 1) << path;
  vtkXMLDataElement* root = parser->GetRootElement();
  std::vector<PvdEntry> entries;
  if (root == nullptr) {
    ADD_FAILURE() << "no root element in " << path;
    return entries;
  }
  EXPECT_STREQ(root->GetName(), "VTKFile");
  EXPECT_STREQ(root->GetAttribute("type"), "Collection");
  vtkXMLDataElement* collection = root->FindNestedElementWithName("Collection");
  if (collection == nullptr) {
    ADD_FAILURE() << "no <Collection> in " << path;
    return entries;
  }
  for (int i = 0; i < collection->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* e = collection->GetNestedElement(i);
    EXPECT_STREQ(e->GetName(), "DataSet");
    const char* time = e->GetAttribute("timestep");
    const char* part = e->GetAttribute("part");
    const char* name = e->GetAttribute("name");
    const char* file = e->GetAttribute("file");
    if (!time || !part || !name || !file) {
      ADD_FAILURE() << "DataSet " << i << " lacks an attribute in " << path;
      continue;
    }
    entries.push_back({std::strtod(time, nullptr), std::atoi(part), name, file});
  }
  return entries;
}

Vec3 distance_from_axis(const Vec3& x, const Vec3& c, const Vec3& a) {
  const Vec3 d = x - c;
  return d - d.dot(a) * a;
}

TEST(VtkOutput, FramesReadBackBitForBitWithCollection) {
  TempDir dir;
  const fs::path out = dir.path() / "nested" / "out";  // the writer creates missing parents
  VtkSeriesWriter writer(out, "till");

  const std::vector<double> times = {0.0, 0.1, 1.0 / 3.0};  // need all 17 digits
  const std::vector<std::size_t> counts = {1000, 1037, 0};
  std::vector<PvdEntry> expected;
  for (std::size_t frame = 0; frame < times.size(); ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    const Particles particles(counts[frame], 42 + frame);
    std::vector<SurfaceFrame> surfaces = {
        plane_surface("base", Vec3(0, 0, -1), Vec3(0, 0, 1), Vec3(1, 0, 0), 2.0, 1.5),
        cylinder_surface("drum", Vec3(0.1, -0.2, 0.3), Vec3(1, 1, 0).normalized(), 0.7, 1.3)};
    surfaces[0].force = Vec3(1.5, -2.25, 1e3 * (frame + 1));
    surfaces[1].force = Vec3(-0.1 * frame, 0.0, -0.0);
    if (frame == 2) {  // a part added mid-run, whose name needs sanitising
      surfaces.push_back(triangle_mesh_surface(
          "blade tip/1", {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)},
          {{0, 1, 2}, {0, 1, 3}, {1, 2, 3}}));
      surfaces.back().force = Vec3(7, 8, 9);
    }
    writer.write_frame(times[frame], particles.view(), surfaces);
    EXPECT_EQ(writer.frames_written(), frame + 1);

    char index[16];
    std::snprintf(index, sizeof(index), "%06zu", frame);
    const std::string particle_file = std::string("till_particles_") + index + ".vtp";
    check_particles(out / particle_file, particles);
    expected.push_back({times[frame], 0, "particles", particle_file});
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
      const std::string stem = sanitise_file_stem(surfaces[k].name);
      const std::string file = "till_" + stem + "_" + index + ".vtp";
      check_surface(out / file, surfaces[k]);
      expected.push_back({times[frame], static_cast<int>(k + 1), stem, file});
    }
    EXPECT_EQ(sanitise_file_stem("blade tip/1"), "blade_tip_1");

    // The collection must be complete after every frame, not only at the end of the run.
    const std::vector<PvdEntry> listed = read_pvd(out / "till.pvd");
    ASSERT_EQ(listed.size(), expected.size());
    for (std::size_t i = 0; i < listed.size(); ++i) {
      EXPECT_EQ(listed[i].time, expected[i].time) << "entry " << i;  // exact round trip
      EXPECT_EQ(listed[i].part, expected[i].part) << "entry " << i;
      EXPECT_EQ(listed[i].name, expected[i].name) << "entry " << i;
      EXPECT_EQ(listed[i].file, expected[i].file) << "entry " << i;
      EXPECT_TRUE(fs::path(listed[i].file).is_relative());
      EXPECT_TRUE(fs::is_regular_file(out / listed[i].file)) << listed[i].file;
    }
    EXPECT_FALSE(fs::exists(out / "till.pvd.tmp"));
  }
}

TEST(VtkOutput, ParticleFileUsesAppendedRawUInt64Headers) {
  TempDir dir;
  VtkSeriesWriter writer(dir.path(), "s");
  const Particles particles(10, 7);
  writer.write_frame(0.0, particles.view(), {});
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName((dir.path() / "s_particles_000000.vtp").c_str());
  ASSERT_EQ(parser->Parse(), 1);
  vtkXMLDataElement* root = parser->GetRootElement();
  ASSERT_NE(root, nullptr);
  EXPECT_STREQ(root->GetAttribute("type"), "PolyData");
  EXPECT_STREQ(root->GetAttribute("header_type"), "UInt64");
  vtkXMLDataElement* appended = root->FindNestedElementWithName("AppendedData");
  ASSERT_NE(appended, nullptr);
  EXPECT_STREQ(appended->GetAttribute("encoding"), "raw");
  vtkXMLDataElement* piece = root->FindNestedElementWithName("PolyData")->GetNestedElement(0);
  int arrays = 0;
  for (int i = 0; i < piece->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* section = piece->GetNestedElement(i);
    for (int j = 0; j < section->GetNumberOfNestedElements(); ++j, ++arrays) {
      EXPECT_STREQ(section->GetNestedElement(j)->GetAttribute("format"), "appended");
    }
  }
  EXPECT_EQ(arrays, 7 + 1 + 2);  // point data, Points, Verts connectivity + offsets
}

TEST(VtkOutput, MissingParticleArrayThrowsAndEmptyFrameKeepsArrays) {
  TempDir dir;
  VtkSeriesWriter writer(dir.path(), "s");
  const Particles particles(5, 3);
  ParticleFrame view = particles.view();
  view.intact_bonds = nullptr;
  try {
    writer.write_frame(0.0, view, {});
    ADD_FAILURE() << "no Error thrown";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("intact_bonds"), std::string::npos) << e.what();
  }
  EXPECT_EQ(writer.frames_written(), 0u);

  writer.write_frame(0.0, ParticleFrame{}, {});  // all views null, n = 0
  vtkSmartPointer<vtkPolyData> data = read_vtp(dir.path() / "s_particles_000000.vtp");
  EXPECT_EQ(data->GetNumberOfPoints(), 0);
  EXPECT_EQ(data->GetPointData()->GetNumberOfArrays(), 7);
  expect_array<double>(data->GetPointData()->GetArray("radius"), VTK_DOUBLE, 1, nullptr, 0,
                       "radius");
}

TEST(VtkSurfaces, CylinderVerticesLieAtRadius) {
  const Vec3 c(0.3, -1.2, 2.0), a = Vec3(0.2, -0.5, 0.9).normalized();
  const double r = 0.45, length = 1.7;
  const SurfaceFrame s = cylinder_surface("tube", c, a, r, length, 48);
  ASSERT_EQ(s.vertices.size(), 96u);
  ASSERT_EQ(s.triangles.size(), 96u);
  for (const Vec3& x : s.vertices) {
    EXPECT_NEAR(distance_from_axis(x, c, a).norm(), r, 1e-12);
    const double h = (x - c).dot(a);
    EXPECT_TRUE(std::abs(h) < 1e-12 || std::abs(h - length) < 1e-12) << h;
  }
  for (const auto& t : s.triangles) {  // wound so normals face away from the axis
    const Vec3 n = (s.vertices[t[1]] - s.vertices[t[0]]).cross(s.vertices[t[2]] - s.vertices[t[0]]);
    const Vec3 centroid = (s.vertices[t[0]] + s.vertices[t[1]] + s.vertices[t[2]]) / 3.0;
    EXPECT_GT(n.dot(distance_from_axis(centroid, c, a)), 0.0);
  }
  EXPECT_THROW(cylinder_surface("bad", c, a, r, length, 2), Error);
  EXPECT_THROW(cylinder_surface("bad", c, Vec3::Zero(), r, length), Error);
  EXPECT_THROW(cylinder_surface("bad", c, a, -r, length), Error);
}

TEST(VtkSurfaces, PlaneHasRequestedAreaAndFacesAlongNormal) {
  const Vec3 p(1, 2, 3), normal = Vec3(0.3, 0.4, 1.2);
  const SurfaceFrame s = plane_surface("wall", p, normal, Vec3(1, 0, 0), 0.75, 2.5);
  double area = 0.0;
  for (const auto& t : s.triangles) {
    const Vec3 n = (s.vertices[t[1]] - s.vertices[t[0]]).cross(s.vertices[t[2]] - s.vertices[t[0]]);
    area += 0.5 * n.norm();
    EXPECT_GT(n.dot(normal), 0.0);
  }
  EXPECT_NEAR(area, 4 * 0.75 * 2.5, 1e-12);
  for (const Vec3& x : s.vertices) EXPECT_NEAR((x - p).dot(normal.normalized()), 0.0, 1e-12);
  EXPECT_THROW(plane_surface("bad", p, normal, 2.0 * normal, 1, 1), Error);
  EXPECT_THROW(plane_surface("bad", p, Vec3::Zero(), Vec3(1, 0, 0), 1, 1), Error);
  EXPECT_THROW(plane_surface("bad", p, normal, Vec3(1, 0, 0), 0, 1), Error);
}

TEST(VtkSurfaces, RejectsBadMeshAndClashingNames) {
  EXPECT_THROW(triangle_mesh_surface("m", {Vec3::Zero()}, {{0, 0, 1}}), Error);
  TempDir dir;
  VtkSeriesWriter writer(dir.path(), "s");
  SurfaceFrame bad;
  bad.name = "bad";
  bad.vertices = {Vec3::Zero()};
  bad.triangles = {{0, 0, -1}};
  EXPECT_THROW(writer.write_frame(0.0, {}, {bad}), Error);
  const SurfaceFrame a = plane_surface("a b", Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), 1, 1);
  const SurfaceFrame b = plane_surface("a/b", Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), 1, 1);
  const SurfaceFrame p =
      plane_surface("particles", Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), 1, 1);
  EXPECT_THROW(writer.write_frame(0.0, {}, {a, b}), Error);
  EXPECT_THROW(writer.write_frame(0.0, {}, {p}), Error);
  EXPECT_EQ(writer.frames_written(), 0u);
  EXPECT_FALSE(fs::exists(writer.collection_path()));
}

void expect_error_naming(const std::function<void()>& f, const std::string& path,
                         const std::string& reason) {
  try {
    f();
    ADD_FAILURE() << "no Error thrown";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
  }
}

// A regular file in the way fails for every user, root included (CI often runs as root).
TEST(VtkOutput, UnwritableDirectoryThrowsErrorNamingPath) {
  TempDir dir;
  const fs::path blocker = dir.path() / "not_a_dir";
  std::ofstream(blocker) << "x";
  const fs::path target = blocker / "out";
  expect_error_naming([&] { VtkSeriesWriter w(target, "s"); }, target.string(), "");

  // The directory vanishes after construction (disk unmounted, cleaned up): write_frame throws.
  const fs::path out = dir.path() / "out";
  VtkSeriesWriter writer(out, "s");
  fs::remove_all(out);
  std::ofstream(out) << "x";
  const Particles particles(3, 1);
  expect_error_naming([&] { writer.write_frame(0.0, particles.view(), {}); },
                      (out / "s_particles_000000.vtp").string(), std::strerror(ENOTDIR));
  EXPECT_EQ(writer.frames_written(), 0u);
}

// A directory without write permission refuses the frame, and the error names
// the file and the reason. Root ignores permission bits (CI runs as root), so
// the write is made in a child process that, as root, first becomes nobody:
// for that user the permission check is real. The child exits 0 only if the
// Error named the path and EACCES; it prints what it saw either way.
TEST(VtkOutput, ReadOnlyDirectoryThrowsErrorNamingPath) {
  TempDir dir;
  const fs::path out = dir.path() / "ro";
  fs::create_directories(out);
  const uid_t nobody = 65534;
  if (::geteuid() == 0) {
    // nobody owns the folder (so only the missing write bit stops it) and can reach it.
    ASSERT_EQ(::chown(out.c_str(), nobody, nobody), 0) << std::strerror(errno);
    fs::permissions(dir.path(), fs::perms::others_exec, fs::perm_options::add);
  }
  fs::permissions(out, fs::perms::owner_read | fs::perms::owner_exec);
  const std::string file = (out / "s_particles_000000.vtp").string();
  EXPECT_EXIT(
      {
        if (::geteuid() == 0 && (::setgid(nobody) != 0 || ::setuid(nobody) != 0)) {
          std::fprintf(stderr, "cannot drop root to test permissions: %s\n", std::strerror(errno));
          std::exit(2);
        }
        VtkSeriesWriter writer(out, "s");
        const Particles particles(3, 1);
        try {
          writer.write_frame(0.0, particles.view(), {});
          std::fprintf(stderr, "no Error thrown: the frame was written into a read-only folder\n");
          std::exit(1);
        } catch (const Error& e) {
          const std::string m = e.what();
          std::fprintf(stderr, "Error: %s\n", e.what());
          const bool named = m.find(file) != std::string::npos &&
                             m.find(std::strerror(EACCES)) != std::string::npos;
          std::exit(named ? 0 : 1);
        }
      },
      ::testing::ExitedWithCode(0), "");
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace
}  // namespace terron
