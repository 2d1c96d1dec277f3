// The vector types of control/: points, velocities and rotations in 3-D (2-D runs keep z = 0).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace herd::control {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

}  // namespace herd::control
