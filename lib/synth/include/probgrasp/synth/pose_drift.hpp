#pragma once
// Systematic camera-pose errors for synthetic recordings (issue 8; thesis 2.2.4: "the 3D
// point cloud of a static scene experiences small motions that depend on the trajectory of
// the sensor. These displacements are not erratic but systematic", attributed to errors in
// the arm's forward kinematics). The reported pose of frame i is the true pose displaced
// smoothly along the trajectory: zero at the first frame, the full magnitude at the last.
#include <cstdint>
#include <vector>

#include "probgrasp/core/transform.hpp"

namespace probgrasp::synth {

struct PoseDriftParams {
  double max_translation_m = 0;  ///< camera-centre displacement at the last frame [m]
  double max_rotation_rad = 0;   ///< rotation angle at the last frame [rad]
  std::uint64_t seed = 1;        ///< draws the start and end directions of both parts
  bool enabled() const { return max_translation_m > 0 || max_rotation_rad > 0; }
};

/// The error of frame i of n (world frame, about the camera centre):
///   s = i / (n - 1), w = s^2 (3 - 2 s) (smoothstep: starts and ends without a jump in rate),
///   dc = max_translation_m * w * u(s), R_err = AngleAxis(max_rotation_rad * w, a(s)),
/// where u(s), a(s) are unit vectors turning from a seeded start to a seeded end direction
/// (normalised linear blend, both pairs drawn within 90 deg of each other). Reported pose:
/// R_rep = R_err R_true, c_rep = c_true + dc. |dc| <= max_translation_m, angle <= max_rotation_rad,
/// both equal at i = n - 1 and zero at i = 0.
struct PoseError {
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};
PoseError poseDrift(const PoseDriftParams& p, size_t i, size_t n);

/// T_true with the error applied (see poseDrift).
Transform applyPoseError(const Transform& T_true, const PoseError& e);

/// The reported poses of a whole trajectory.
std::vector<Transform> driftPoses(const std::vector<Transform>& truth, const PoseDriftParams& p);

}  // namespace probgrasp::synth
