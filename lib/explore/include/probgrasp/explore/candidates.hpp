#pragma once
// View candidates on a hemisphere over the target (thesis eq 61-63, THESIS-NOTES note 9):
// theta = polar angle from the vertical, phi = azimuth,
//   p = c + r (sin theta cos phi, sin theta sin phi, cos theta),  c = bbox centre,
// optical axis (camera z) towards c, image x along rising phi, image y along rising theta
// (R = [u_phi, u_theta, -u_r], a right-handed camera frame; OpenCV axes: x right, y down).
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "probgrasp/core/transform.hpp"

namespace probgrasp::explore {

/// The candidate set C = Theta x Phi x r (eq 61). Defaults: Table 9's 16 candidates.
struct CandidateParams {
  std::vector<double> theta_deg{15.0, 30.0};  ///< polar angles from the vertical [deg], each in [0, 90]
  int phi_count = 8;            ///< azimuths phi_k = phi_offset + k * 360 / phi_count, k = 1..phi_count [1]
  double phi_offset_deg = 0.0;  ///< [deg]
  /// Radius rule (eq 61): r = half the bbox diagonal + min_range_m + range_margin_m, so that
  /// the gap between the box and the sphere exceeds the camera's minimum range.
  double min_range_m = 0.25;     ///< D435 minimum depth [m]
  double range_margin_m = 0.01;  ///< keeps the gap strictly greater [m]
  double radius_m = 0.0;         ///< > 0: a fixed radius instead of the rule [m]
  nlohmann::json toJson() const;
};

struct ViewCandidate {
  int index = 0;         ///< position in the candidate list (theta-major, then k = 1..phi_count)
  double theta_rad = 0;  ///< polar angle from the vertical
  double phi_rad = 0;    ///< azimuth
  double radius_m = 0;
  Transform T_W_C = Transform::Identity();  ///< camera pose in world (eq 62-63)
};

/// The sphere radius the rule gives for `bbox` (or params.radius_m when > 0) [m].
double candidateRadius(const Eigen::AlignedBox3d& bbox, const CandidateParams& p);

/// The camera pose at (theta, phi, r) around `centre` (eq 62-63 with note 9).
Transform candidatePose(const Eigen::Vector3d& centre, double theta_rad, double phi_rad, double radius_m);

/// All candidates for the box. Throws UsageError naming the field for an empty box, an
/// angle outside [0, 90] deg, phi_count < 1 or a non-positive range.
std::vector<ViewCandidate> makeCandidates(const Eigen::AlignedBox3d& bbox, const CandidateParams& p);

}  // namespace probgrasp::explore
