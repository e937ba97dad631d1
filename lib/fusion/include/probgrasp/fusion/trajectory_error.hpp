#pragma once
// Trajectory errors as the TUM RGB-D benchmark defines them (Sturm et al. 2012, sec. VI):
//  ATE: align the estimate to the ground truth with the least-squares rigid motion S
//       (Horn 1987 / Umeyama 1991, no scale), then RMSE over i of |t(Q_i^-1 S P_i)|.
//  RPE for a fixed interval delta: E_i = (Q_i^-1 Q_{i+delta})^-1 (P_i^-1 P_{i+delta}),
//       RMSE over i of |t(E_i)| and of the rotation angle of E_i.
// Q = ground truth, P = estimate, associated by index (same length).
#include <vector>

#include "probgrasp/core/transform.hpp"

namespace probgrasp::fusion {

struct TrajectoryError {
  size_t n = 0;
  double ate_rmse_m = 0;
  double rpe_translation_rmse_m = 0;            ///< per `delta` frames [m]
  double rpe_rotation_rmse_rad = 0;             ///< per `delta` frames [rad]
  Transform alignment = Transform::Identity();  ///< S of the ATE (ground truth <- estimate)
};

/// Throws UsageError (field "trajectory") for different lengths, fewer than 3 poses
/// (no unique alignment) or delta < 1.
TrajectoryError trajectoryError(const std::vector<Transform>& ground_truth, const std::vector<Transform>& estimate,
                                size_t delta = 1);

}  // namespace probgrasp::fusion
