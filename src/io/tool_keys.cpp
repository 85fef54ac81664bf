#include "io/tool_keys.hpp"

#include <filesystem>

namespace terron {

ToolMeshKeys read_tool_mesh_keys(StrictTable& t, const std::string& file_path,
                                 double default_scale) {
  // Scenario tools called the mesh `file` and tillage tools `mesh`: one name
  // now, and the other is refused (the edit distance is too far for finish()
  // to suggest it).
  if (t.has("file"))
    t.fail("file",
           "the tool's mesh file is given by 'mesh' in every file kind "
           "(did you mean 'mesh'?)");
  ToolMeshKeys k;
  k.mesh = t.string("mesh");
  const std::filesystem::path f(k.mesh);
  k.path = f.is_absolute()
               ? f.lexically_normal().string()
               : (std::filesystem::path(file_path).parent_path() / f).lexically_normal().string();
  k.scale = t.number("scale", default_scale);
  if (!(k.scale > 0)) t.fail("scale", "must be > 0 (file units to m: 0.001 for a file in mm)");
  k.search = t.string("search", k.search);
  if (k.search != "grid" && k.search != "fcl")
    t.fail("search", "allowed: \"grid\" (default) or \"fcl\"");
  return k;
}

}  // namespace terron
