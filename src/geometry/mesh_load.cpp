// assimp-based mesh reader (see mesh_load.hpp). Every failure becomes one terron::Error whose
// message starts with the file name, so a user with several tool files knows which one to fix.
#include "geometry/mesh_load.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/error.hpp"

namespace terron {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw Error("mesh file '" + path + "': " + reason);
}

std::string format_vec(double x, double y, double z) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << x << ", " << y << ", " << z << ")";
  return s.str();
}

// Checked on the raw scene, before assimp's joining reorders vertices, so that the reported
// index and face match what the file contains.
void require_finite(const std::string& path, const aiScene& scene) {
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
      const aiVector3D& p = mesh.mVertices[i];
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) continue;
      std::string where;
      for (unsigned f = 0; f < mesh.mNumFaces && where.empty(); ++f) {
        for (unsigned k = 0; k < mesh.mFaces[f].mNumIndices; ++k) {
          if (mesh.mFaces[f].mIndices[k] == i) {
            where = " (face " + std::to_string(f) + ", corner " + std::to_string(k) +
                    ", counting from 0)";
            break;
          }
        }
      }
      fail(path, "vertex " + std::to_string(i) + where + " of mesh " + std::to_string(m) +
                     " is not finite: " + format_vec(p.x, p.y, p.z));
    }
  }
}

// Before post-processing, which would drop points and lines and then fail with a message
// about "meshes" that does not tell the user the file has no surface.
void require_surface(const std::string& path, const aiScene& scene) {
  std::size_t polygons = 0, others = 0;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    for (unsigned f = 0; f < scene.mMeshes[m]->mNumFaces; ++f) {
      (scene.mMeshes[m]->mFaces[f].mNumIndices >= 3 ? polygons : others)++;
    }
  }
  if (polygons == 0) {
    fail(path, others == 0 ? std::string("contains no triangles (no faces at all)")
                           : "contains no triangles (only " + std::to_string(others) +
                                 " points or line segments)");
  }
}

void check_transform(const std::string& path, const MeshTransform& t) {
  if (!(std::isfinite(t.scale) && t.scale > 0.0)) {
    fail(path, "scale must be a finite positive number, got " + std::to_string(t.scale));
  }
  // A reflection would silently turn outward normals inward, a shear would change the shape.
  const double ortho_err =
      (t.rotation.transpose() * t.rotation - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (!t.rotation.allFinite() || !(ortho_err < 1e-9) || t.rotation.determinant() < 0.0) {
    fail(path, "rotation must be a proper rotation matrix (orthonormal, determinant +1)");
  }
  if (!t.translation.allFinite()) fail(path, "translation is not finite");
}

struct Collector {
  const MeshTransform& t;
  TriangleMesh out;
  // Exact-coordinate weld across meshes of one file (assimp joins only within one mesh).
  std::map<std::array<double, 3>, Index> index_of;

  Index add_vertex(const Vec3& p_file) {
    // +0.0 folds -0.0 into +0.0 so that both weld to one vertex.
    const std::array<double, 3> key{p_file.x() + 0.0, p_file.y() + 0.0, p_file.z() + 0.0};
    auto [it, inserted] = index_of.try_emplace(key, static_cast<Index>(out.vertices.size()));
    if (inserted) out.vertices.push_back(t.apply(p_file));
    return it->second;
  }

  void visit(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent) {
    const aiMatrix4x4 m = parent * node.mTransformation;
    for (unsigned k = 0; k < node.mNumMeshes; ++k) {
      const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
      std::vector<Index> ids(mesh.mNumVertices);
      for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
        const aiVector3D p = m * mesh.mVertices[i];
        ids[i] = add_vertex(Vec3(p.x, p.y, p.z));
      }
      for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
        const aiFace& face = mesh.mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines carry no surface
        out.triangles.push_back(
            {ids[face.mIndices[0]], ids[face.mIndices[1]], ids[face.mIndices[2]]});
      }
    }
    for (unsigned c = 0; c < node.mNumChildren; ++c) visit(scene, *node.mChildren[c], m);
  }
};

}  // namespace

MeshTransform MeshTransform::from_euler_deg(double scale, const Vec3& rot_deg,
                                            const Vec3& translation) {
  const double k = M_PI / 180.0;
  MeshTransform t;
  t.scale = scale;
  t.rotation = (Eigen::AngleAxisd(rot_deg.z() * k, Vec3::UnitZ()) *
                Eigen::AngleAxisd(rot_deg.y() * k, Vec3::UnitY()) *
                Eigen::AngleAxisd(rot_deg.x() * k, Vec3::UnitX()))
                   .toRotationMatrix();
  t.translation = translation;
  return t;
}

TriangleMesh load_mesh(const std::string& path, const MeshTransform& t) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(path, "file not found");
  if (!fs::is_regular_file(path, ec)) fail(path, "not a regular file");
  const auto size = fs::file_size(path, ec);
  if (ec) fail(path, "cannot read the file size: " + ec.message());
  if (size == 0) fail(path, "the file is empty (0 bytes)");
  check_transform(path, t);

  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                  aiComponent_COLORS | aiComponent_TEXCOORDS);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(path, 0);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    fail(path, "not a readable mesh: " + std::string(importer.GetErrorString()));
  }
  require_finite(path, *scene);
  require_surface(path, *scene);
  // Stripping normals and other per-corner attributes first lets JoinIdenticalVertices weld
  // STL corners by position (assimp orders RemoveComponent before joining).
  scene = importer.ApplyPostProcessing(aiProcess_RemoveComponent | aiProcess_Triangulate |
                                       aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    fail(path, "not a readable mesh: " + std::string(importer.GetErrorString()));
  }

  Collector c{t, {}, {}};
  c.visit(*scene, *scene->mRootNode, aiMatrix4x4());
  if (c.out.triangles.empty()) fail(path, "contains no triangles");
  return std::move(c.out);
}

}  // namespace terron
