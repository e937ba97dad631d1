#pragma once
// Utility of a view (thesis eq 69-71, THESIS-NOTES note 11).
#include <vector>

#include <Eigen/Geometry>

namespace probgrasp::explore {

/// Eq 71: the great-circle angle [rad] between the directions from the sphere centre to the
/// camera and to the candidate, acos(u1 . u2) (note 11; the radius is ignored on purpose).
/// 0 when either point coincides with the centre.
double greatCircleCost(const Eigen::Vector3d& centre, const Eigen::Vector3d& camera_W,
                       const Eigen::Vector3d& candidate_W);

/// Eq 69: U_i = (1 - gamma) H_i / sum |H| - gamma g_i / sum |g|, the sums over all
/// candidates; a term whose sum is 0 contributes 0. gamma in [0, 1]. The thesis divides by
/// sum H, which equals sum |H| for positive gains; differential entropy (eq 68) turns
/// negative once W > 2 pi e, and dividing by a negative sum would invert the ranking.
std::vector<double> utilities(const std::vector<double>& gains, const std::vector<double>& costs, double gamma);

}  // namespace probgrasp::explore
