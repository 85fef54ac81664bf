// The tool mesh of a tillage file, loaded and checked as the pass will use it
// (scaled, rotated to the rake), when the file is read: a broken mesh is then
// refused by `terron check` and at the start of `terron run`, not after the
// soil bin was made (minutes).
#pragma once
#include <cstddef>
#include <string>

#include "tillage/tillage_file.hpp"

namespace terron {

struct TillageToolCheck {
  std::string summary;        // the mesh check's report, for terron check
  std::size_t triangles = 0;  // after repairs
  double width = 0;           // m across y: what the reference uses when [tool] width = 0
};

// Throws terron::Error naming the mesh file and its problem (missing, empty, not a mesh, no
// triangle left after repairs, or, with periodic sides, straddling the bin's edges).
TillageToolCheck check_tillage_tool(const TillageSpec& spec);

}  // namespace terron
