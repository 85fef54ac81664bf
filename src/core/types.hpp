// Basic numeric types shared by every module. SI units throughout.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace terron {

using Vec3 = Eigen::Vector3d;  // 3 packed doubles (static alignment pinned to 16 in CMake)
using Mat3 = Eigen::Matrix3d;
using Index = std::int32_t;

}  // namespace terron

namespace terron {
// Below this many items a loop runs serially: a parallel region costs more
// than it saves (and the result is the same either way).
constexpr std::int64_t kParallelMin = 4096;
}  // namespace terron
