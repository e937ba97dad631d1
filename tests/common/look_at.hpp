#pragma once
// A camera pose for synthetic test views: at `eye`, optical axis (+z) towards `target`,
// OpenCV axes (x right, y down), image "up" towards world +z; straight down falls back to
// x = world x.
#include <Eigen/Geometry>

#include "probgrasp/core/transform.hpp"

namespace probgrasp::test_support {

inline Transform lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Transform T = Transform::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

}  // namespace probgrasp::test_support
