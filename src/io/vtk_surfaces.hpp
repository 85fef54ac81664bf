// Triangulations of analytic walls, only for output: contact uses the exact analytic shapes, so
// these need to look right in ParaView, not to be fine. Triangles are wound so that their normals
// point to the side particles are on (the plane's normal, the tube's outside).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "io/vtk_writer.hpp"

namespace terron {

// Rectangle centred on point, spanning +-half_u along in_plane_u (projected onto the plane) and
// +-half_v along normal x u. Throws Error for a zero normal, u parallel to it, or a size <= 0.
SurfaceFrame plane_surface(std::string name, const Vec3& point, const Vec3& normal,
                           const Vec3& in_plane_u, double half_u, double half_v);

// Open tube (no end caps) from base_centre to base_centre + length * axis, with `segments`
// vertices per ring, all exactly at `radius` from the axis.
SurfaceFrame cylinder_surface(std::string name, const Vec3& base_centre, const Vec3& axis_unit,
                              double radius, double length, int segments = 48);

// A mesh already in world coordinates; throws Error for an index outside the vertex list.
SurfaceFrame triangle_mesh_surface(std::string name, const std::vector<Vec3>& vertices,
                                   const std::vector<std::array<Index, 3>>& triangles);

}  // namespace terron
