#pragma once
// Basic types every layer may include (scene reader, components, model, step, io).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>

namespace nf {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

inline constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace nf
