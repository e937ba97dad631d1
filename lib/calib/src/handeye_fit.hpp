#pragma once
// Private pieces of the hand-eye calibration shared by handeye.cpp (the pipeline),
// handeye_refine.cpp (the Ceres problem) and handeye_check.cpp (leave-one-view-out).
#include <functional>
#include <vector>

#include "probgrasp/calib/handeye.hpp"

namespace probgrasp::calib::detail {

/// M_i with T_C_T_i = X^-1 * M_i * Y (handeye.hpp).
Transform chainMiddle(const HandEyeObservation& v, HandEyeMode mode);
/// Sum of squared 2D reprojection errors of a view's points through T_C_T [px^2].
double sumSquaredError(const HandEyeObservation& v, const Transform& T_C_T, const Intrinsics& k);
/// Chordal L2 mean of rigid transforms (translations averaged, rotation = SO(3) projection
/// of the summed matrices).
Transform averageTransforms(const std::vector<Transform>& ts);

/// One solution: X, Y, the intrinsics it used and the robot pose corrections D_i it
/// estimated (eye-in-hand T_B_E_i -> T_B_E_i D_i, eye-to-hand likewise at the flange).
struct HandEyeFit {
  Transform X = Transform::Identity(), Y = Transform::Identity();
  Intrinsics k;
  std::vector<Transform> robot_corrections;  ///< empty = none
  int iterations = 0;
  double intrinsics_rel_sigma = 0;
};

/// Per-view PnP with intrinsics k.
std::vector<Transform> pnpPoses(const std::vector<HandEyeObservation>& views, const Intrinsics& k);
/// Closed form (params.method, Park-preconditioned) and Y averaged over the views.
HandEyeFit fitClosedForm(const std::vector<HandEyeObservation>& views, const Intrinsics& k,
                         const HandEyeParams& params);
/// The joint Ceres refinement from `start`: X, Y, per-view robot corrections with the
/// params' robot sigmas as priors, reprojection residuals / sigma_px with a Huber loss;
/// also fx fy cx cy when `intrinsics` (then intrinsics_rel_sigma from the covariance).
HandEyeFit fitRefined(const std::vector<HandEyeObservation>& views, const HandEyeFit& start,
                      const HandEyeParams& params, double sigma_px, bool intrinsics);

using HandEyeFitter = std::function<HandEyeFit(const std::vector<HandEyeObservation>&)>;
/// Leave-one-view-out check of `fit` (how the solution was made, refitted without each
/// view) and the target-pose spread of the full solution `full`.
HandEyeCheck checkSolution(const std::vector<HandEyeObservation>& views, const HandEyeFit& full,
                           const HandEyeFitter& fit, HandEyeMode mode);

}  // namespace probgrasp::calib::detail
