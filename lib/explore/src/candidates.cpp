// Eq 61-63 with THESIS-NOTES note 9.
#include "probgrasp/explore/candidates.hpp"

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"

namespace probgrasp::explore {
namespace {
constexpr double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180.0; }
}  // namespace

nlohmann::json CandidateParams::toJson() const {
  return {{"theta_deg", theta_deg},     {"phi_count", phi_count},           {"phi_offset_deg", phi_offset_deg},
          {"min_range_m", min_range_m}, {"range_margin_m", range_margin_m}, {"radius_m", radius_m}};
}

double candidateRadius(const Eigen::AlignedBox3d& bbox, const CandidateParams& p) {
  if (p.radius_m > 0) return p.radius_m;
  // The box point farthest from the centre is a corner at half the diagonal; a sphere of
  // radius half_diagonal + gap keeps every point of its surface at least `gap` from the box.
  return 0.5 * bbox.sizes().norm() + p.min_range_m + p.range_margin_m;
}

Transform candidatePose(const Eigen::Vector3d& centre, double theta, double phi, double r) {
  const double st = std::sin(theta), ct = std::cos(theta), sp = std::sin(phi), cp = std::cos(phi);
  const Eigen::Vector3d u_r(st * cp, st * sp, ct);       // dp/dr
  const Eigen::Vector3d u_theta(ct * cp, ct * sp, -st);  // dp/dtheta / r
  const Eigen::Vector3d u_phi(-sp, cp, 0.0);             // dp/dphi / (r sin theta), defined at theta = 0 too
  Transform T = Transform::Identity();
  // Eq 63 with note 9: image x along rising phi, image y along rising theta, z to the centre.
  T.linear().col(0) = u_phi;
  T.linear().col(1) = u_theta;
  T.linear().col(2) = -u_r;
  T.translation() = centre + r * u_r;  // eq 62 (note 9)
  return T;
}

std::vector<ViewCandidate> makeCandidates(const Eigen::AlignedBox3d& bbox, const CandidateParams& p) {
  if (bbox.isEmpty() || !bbox.min().allFinite() || !bbox.max().allFinite() || (bbox.sizes().array() <= 0).any())
    throwUsageError("bbox", "the target box must be finite and non-empty");
  if (p.theta_deg.empty()) throwUsageError("theta_deg", "needs at least one polar angle");
  for (double t : p.theta_deg)
    if (!(t >= 0 && t <= 90))
      throwUsageError("theta_deg", "polar angles must lie in [0, 90] deg, got " + std::to_string(t));
  if (p.phi_count < 1) throwUsageError("phi_count", "must be >= 1");
  if (!std::isfinite(p.phi_offset_deg)) throwUsageError("phi_offset_deg", "must be finite");
  if (!(p.radius_m > 0)) {
    if (!(p.min_range_m > 0) || !std::isfinite(p.min_range_m)) throwUsageError("min_range_m", "must be > 0 metres");
    if (!(p.range_margin_m >= 0) || !std::isfinite(p.range_margin_m))
      throwUsageError("range_margin_m", "must be >= 0 metres");
  } else if (!std::isfinite(p.radius_m)) {
    throwUsageError("radius_m", "must be finite");
  }
  const double r = candidateRadius(bbox, p);
  const Eigen::Vector3d c = bbox.center();
  std::vector<ViewCandidate> out;
  for (double t : p.theta_deg)
    for (int k = 1; k <= p.phi_count; ++k) {  // eq 61: phi = k 45 deg, k = 1..8
      ViewCandidate v;
      v.index = static_cast<int>(out.size());
      v.theta_rad = deg(t);
      v.phi_rad = deg(p.phi_offset_deg + k * 360.0 / p.phi_count);
      v.radius_m = r;
      v.T_W_C = candidatePose(c, v.theta_rad, v.phi_rad, r);
      out.push_back(v);
    }
  return out;
}

}  // namespace probgrasp::explore
