#include "world/tool_build.hpp"

#include "core/error.hpp"

namespace terron {

ToolMesh load_tool_mesh(const std::string& path, const MeshTransform& transform,
                        const std::string& where) {
  ToolMesh m;
  try {
    m.mesh = load_mesh(path, transform);
  } catch (const Error& e) {
    if (where.empty()) throw;
    throw Error(where + ": " + e.what());  // load_mesh names the file
  }
  try {
    m.report = check_and_repair(m.mesh);
  } catch (const Error& e) {
    if (where.empty()) throw;
    throw Error(where + ": " + path + ": " + e.what());  // the repairs do not
  }
  return m;
}

Tool build_tool(const std::string& name, ToolMesh m, MeshSearchKind search, double query_radius,
                const std::string& path, std::uint16_t material, const Vec3& reference_point) {
  return make_tool(name, make_tool_shape(std::move(m.mesh), search, query_radius, path, m.report),
                   material, reference_point);
}

}  // namespace terron
