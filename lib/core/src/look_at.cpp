#include "probgrasp/core/look_at.hpp"

#include <cmath>

namespace probgrasp {

Transform lookAtWithXAxis(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& x_axis) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Matrix3d R;
  R.col(0) = x_axis;
  R.col(1) = z.cross(x_axis).normalized();
  R.col(2) = z;
  Transform T = Transform::Identity();
  T.linear() = R;
  T.translation() = eye;
  return T;
}

Transform lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  return lookAtWithXAxis(eye, target, x.normalized());
}

Eigen::Vector3d azimuthXAxis(double phi_rad) { return {-std::sin(phi_rad), std::cos(phi_rad), 0.0}; }

}  // namespace probgrasp
