// Eq 69 and eq 71 (THESIS-NOTES note 11).
#include "probgrasp/explore/utility.hpp"

#include <algorithm>
#include <cmath>

#include "probgrasp/core/error.hpp"

namespace probgrasp::explore {

double greatCircleCost(const Eigen::Vector3d& centre, const Eigen::Vector3d& camera_W,
                       const Eigen::Vector3d& candidate_W) {
  const Eigen::Vector3d a = camera_W - centre, b = candidate_W - centre;
  const double na = a.norm(), nb = b.norm();
  if (!(na > 0) || !(nb > 0)) return 0.0;
  // atan2 of |a x b| and a . b: the same angle as acos(u1 . u2), accurate near 0 and pi.
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

std::vector<double> utilities(const std::vector<double>& gains, const std::vector<double>& costs, double gamma) {
  if (gains.size() != costs.size()) throwUsageError("utilities", "gains and costs differ in size");
  if (!(gamma >= 0 && gamma <= 1)) throwUsageError("gamma", "must lie in [0, 1]");
  double sum_h = 0, sum_g = 0;
  for (size_t i = 0; i < gains.size(); ++i) {
    sum_h += std::abs(gains[i]);
    sum_g += std::abs(costs[i]);
  }
  std::vector<double> u(gains.size());
  for (size_t i = 0; i < gains.size(); ++i)
    u[i] = (1 - gamma) * (sum_h != 0 ? gains[i] / sum_h : 0.0) - gamma * (sum_g != 0 ? costs[i] / sum_g : 0.0);
  return u;
}

}  // namespace probgrasp::explore
