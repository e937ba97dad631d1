#pragma once
// Shared pieces of the view-sphere cameras of synth:bin and synth:tabletop
// (THESIS-NOTES note 9 conventions).
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/core/random.hpp"
#include "probgrasp/core/transform.hpp"

namespace probgrasp::synth::detail {

/// The indices 0..n-1 in a random order (Fisher-Yates on `rng`): one stratification band
/// per view, visited in random order.
inline std::vector<int> shuffledBands(int n, Rng& rng) {
  std::vector<int> band(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) band[i] = i;
  for (int i = n - 1; i > 0; --i) std::swap(band[i], band[static_cast<int>(uniform01(rng) * (i + 1))]);
  return band;
}

/// Camera at `position` with its optical axis (+z) towards `target` and the image x-axis
/// along increasing azimuth, d/dphi of the position direction = (-sin phi, cos phi, 0)
/// (defined also straight above the target).
inline Transform cameraLookingAt(const Eigen::Vector3d& position, const Eigen::Vector3d& target, double azimuth_rad) {
  const Eigen::Vector3d z = (target - position).normalized();
  const Eigen::Vector3d x(-std::sin(azimuth_rad), std::cos(azimuth_rad), 0.0);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x).normalized();
  R.col(2) = z;
  Transform T = Transform::Identity();
  T.linear() = R;
  T.translation() = position;
  return T;
}

}  // namespace probgrasp::synth::detail
