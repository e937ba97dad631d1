#pragma once
// The support plane (the table top) that blocks the hand, the wrist and the arm in the
// planner's checks (issue 14 "the environment in the check", beyond the thesis): given by
// the caller (the dataset's workspace, a flag), or fitted to the fused surface by RANSAC
// (PCL SACSegmentation, SACMODEL_PLANE, least-squares refinement on the inliers).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/fusion/fusion.hpp"

namespace probgrasp::grasp {

/// The plane n . x = offset_m in world [m], n of unit length pointing to the free side
/// (up, away from the table).
struct SupportPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset_m = 0;
  /// Signed distance of x from the plane [m], > 0 on the free side.
  double height(const Eigen::Vector3d& x) const { return normal.dot(x) - offset_m; }
  nlohmann::json toJson() const;  ///< {"normal": [x, y, z], "offset_m": d}
};

/// The plane A x + B y + C z = D from (A, B, C, D), normalized so that |(A, B, C)| = 1.
/// UsageError naming `field` when a coefficient is not finite or (A, B, C) is zero.
SupportPlane planeFromCoefficients(const Eigen::Vector4d& abcd, const std::string& field);

struct PlaneFitParams {
  double distance_threshold_m = 0.005;  ///< RANSAC inlier distance
  int max_iterations = 1000;            ///< RANSAC iterations
  /// The plane is accepted as a support only when its normal lies within max_tilt_rad of
  /// `up` (the normal is then turned to point up) and it holds at least min_inliers points
  /// and min_inlier_fraction of the points fitted.
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double max_tilt_rad = 0.5235987755982988;  ///< 30 deg
  size_t min_inliers = 50;
  double min_inlier_fraction = 0.2;
};

struct PlaneFit {
  std::optional<SupportPlane> plane;  ///< none: no plane passed the acceptance test
  size_t points = 0, inliers = 0;
  std::string rejected;  ///< why no plane was accepted (empty when one was)
};

/// RANSAC plane fit (PCL SACSegmentation, SACMODEL_PLANE, optimized coefficients) of
/// `points` [m]. Deterministic: PCL's sample consensus draws from its fixed seed.
PlaneFit fitSupportPlane(const std::vector<Eigen::Vector3d>& points, const PlaneFitParams& p = {});

/// The fused surface (eq 53-54 extraction with the volume's threshold) outside `target`
/// (the object stands on the plane, its own faces must not be fitted), fitted as above.
PlaneFit fitSupportPlane(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp,
                         const Eigen::AlignedBox3d& target, const PlaneFitParams& p = {});

}  // namespace probgrasp::grasp
