// The keys of a mesh tool that scenario [[tools]] and tillage [tool] tables
// share, read in one place so that both dialects spell them alike: `mesh`
// (the file), `scale` and `search`.
#pragma once
#include <string>

#include "geometry/mesh_search.hpp"
#include "io/strict_toml.hpp"

namespace terron {

struct ToolMeshKeys {
  std::string mesh;             // as written in the file
  std::string path;             // resolved against the folder of the file that names it
  double scale = 1.0;           // file units to m (0.001 for a file in mm)
  std::string search = "grid";  // "grid" or "fcl"
};

// The candidate search a `search` value (already checked) names.
inline MeshSearchKind mesh_search_kind(const std::string& search) {
  return search == "fcl" ? MeshSearchKind::kFcl : MeshSearchKind::kGrid;
}

// `file_path` is the scenario or tillage file the table is in. The old
// scenario key `file` is refused, naming `mesh`. The default scale stays each
// dialect's own (1 in a scenario, 0.001 in a tillage file: meshes in mm), so
// that a file without `scale` keeps its meaning.
ToolMeshKeys read_tool_mesh_keys(StrictTable& t, const std::string& file_path,
                                 double default_scale);

}  // namespace terron
