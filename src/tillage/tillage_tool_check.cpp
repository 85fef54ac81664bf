#include "tillage/tillage_tool_check.hpp"

#include <algorithm>
#include <sstream>

#include "core/error.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_load.hpp"
#include "tillage/tillage_pass.hpp"
#include "world/tool_build.hpp"

namespace terron {

TillageToolCheck check_tillage_tool(const TillageSpec& t) {
  TillageToolCheck c;
  try {
    // As run_tillage_pass places it: rotated to the rake, centred across y.
    const Vec3 rot(0, t.rotate_for_rake ? t.rake_angle_deg - 90.0 : 0.0, 0);
    ToolMesh tm =
        load_tool_mesh(t.mesh_path, MeshTransform::from_euler_deg(t.mesh_scale, rot, Vec3::Zero()));
    const TriangleMesh& mesh = tm.mesh;
    c.summary = tm.report.summary();
    c.triangles = mesh.num_triangles();
    Aabb b = mesh.bounds();
    const double centre = 0.5 * (b.min.y() + b.max.y());
    b.min.y() -= centre;
    b.max.y() -= centre;
    c.width = std::min(t.bin_width, b.max.y() - b.min.y());
    if (!(c.width > 0))
      throw Error("the tool has no width across the bin (y); is the mesh flat in y?");
    if (t.periodic_sides) check_tool_in_period(b, t.bin_width, t.soil.radius_max, t.mesh_path);
  } catch (const Error& e) {
    // load_mesh names the file; the repairs do not.
    const std::string what = e.what();
    throw Error(what.find(t.mesh_path) == std::string::npos ? t.mesh_path + ": " + what : what);
  }
  return c;
}

}  // namespace terron
