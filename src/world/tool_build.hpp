// The one way a mesh tool is made from its file, for scenario [[tools]] and
// the tillage pass alike: load and transform, check and repair, then the
// shape with its candidate search and the Tool at its reference point.
#pragma once
#include <string>

#include "geometry/mesh_check.hpp"
#include "geometry/mesh_load.hpp"
#include "world/tool.hpp"

namespace terron {

struct ToolMesh {
  TriangleMesh mesh;
  MeshReport report;
};

// `where` (file:line: [[tools]] 'name') prefixes errors; empty leaves them as
// load_mesh and check_and_repair word them.
ToolMesh load_tool_mesh(const std::string& path, const MeshTransform& transform,
                        const std::string& where = "");

// query_radius is the typical r_max + skin (the candidate search's reach).
Tool build_tool(const std::string& name, ToolMesh m, MeshSearchKind search, double query_radius,
                const std::string& path, std::uint16_t material, const Vec3& reference_point);

}  // namespace terron
