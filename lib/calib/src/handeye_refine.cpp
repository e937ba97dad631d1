// The joint hand-eye refinement (issue 18): X, Y and a correction D_i of every robot pose,
// each D_i with the robot's pose repeatability as a zero-mean Gaussian prior, on the
// reprojection error of every target point (weighted by the image noise, Huber loss).
// Without the D_i the refinement has to explain robot pose error by moving X and Y (and K,
// when free): on a real Panda set it moved X by 5.2 mm / 3.35 deg and worsened the
// target-pose spread. MAP estimate:
//   min  sum_ij rho(|pi(K, X^-1 M_i(D_i) Y p_j) - u_ij|^2 / sigma_px^2)
//      + sum_i |r(D_i)|^2 / sigma_rad^2 + |t(D_i)|^2 / sigma_m^2
// eye-in-hand M_i(D) = (T_B_E_i D)^-1 = D^-1 T_B_E_i^-1; eye-to-hand M_i(D) = T_B_E_i D.
#include <cmath>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <spdlog/spdlog.h>

#include "handeye_fit.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::calib::detail {
namespace {

void toParams(const Transform& t, double* out) {
  const Eigen::AngleAxisd aa(t.linear());
  const Eigen::Vector3d v = aa.axis() * aa.angle();
  for (int i = 0; i < 3; ++i) out[i] = v[i], out[3 + i] = t.translation()[i];
}
Transform fromParams(const double* p) {
  const Eigen::Vector3d v(p[0], p[1], p[2]);
  Transform t = Transform::Identity();
  if (v.norm() > 0) t.linear() = Eigen::AngleAxisd(v.norm(), v.normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p[3], p[4], p[5]);
  return t;
}

/// q = R(a) p + t for a 6-vector (angle-axis a, translation t).
template <typename T>
void applyRigid(const T* rt, const T* p, T* q) {
  ceres::AngleAxisRotatePoint(rt, p, q);
  for (int i = 0; i < 3; ++i) q[i] += rt[3 + i];
}
/// q = R(a)^T (p - t).
template <typename T>
void applyRigidInverse(const T* rt, const T* p, T* q) {
  const T d[3] = {p[0] - rt[3], p[1] - rt[4], p[2] - rt[5]};
  const T inv[3] = {-rt[0], -rt[1], -rt[2]};
  ceres::AngleAxisRotatePoint(inv, d, q);
}

// Reprojection residual of one target point through X^-1 M(D) Y, divided by sigma_px.
struct ReprojectionCost {
  ReprojectionCost(const Eigen::Vector3d& p, const Eigen::Vector2d& uv, const Transform& m, bool in_hand,
                   double sigma_px)
      : p_(p), uv_(uv), m_(m), in_hand_(in_hand), inv_sigma_(1.0 / sigma_px) {}
  template <typename T>
  bool operator()(const T* x, const T* y, const T* d, const T* k, T* residual) const {
    // x, y, d: angle-axis (3) + translation (3); k: fx fy cx cy.
    const T p[3] = {T(p_.x()), T(p_.y()), T(p_.z())};
    T q[3], r[3], s[3];
    applyRigid(y, p, q);
    if (!in_hand_) applyRigid(d, q, r), std::copy(r, r + 3, q);  // eye-to-hand: T_B_E D (Y p)
    for (int i = 0; i < 3; ++i) {
      r[i] = T(m_.translation()[i]);
      for (int j = 0; j < 3; ++j) r[i] += T(m_.linear()(i, j)) * q[j];
    }
    if (in_hand_) applyRigidInverse(d, r, q), std::copy(q, q + 3, r);  // eye-in-hand: D^-1 T_B_E^-1 (Y p)
    applyRigidInverse(x, r, s);
    residual[0] = (k[0] * s[0] / s[2] + k[2] - T(uv_.x())) * T(inv_sigma_);
    residual[1] = (k[1] * s[1] / s[2] + k[3] - T(uv_.y())) * T(inv_sigma_);
    return true;
  }
  Eigen::Vector3d p_;
  Eigen::Vector2d uv_;
  Transform m_;
  bool in_hand_;
  double inv_sigma_;
};

// Zero-mean Gaussian prior on a robot pose correction.
struct RobotPrior {
  RobotPrior(double sigma_rad, double sigma_m) : inv_r_(1.0 / sigma_rad), inv_t_(1.0 / sigma_m) {}
  template <typename T>
  bool operator()(const T* d, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = d[i] * T(inv_r_), residual[3 + i] = d[3 + i] * T(inv_t_);
    return true;
  }
  double inv_r_, inv_t_;
};

}  // namespace

HandEyeFit fitRefined(const std::vector<HandEyeObservation>& views, const HandEyeFit& start,
                      const HandEyeParams& params, double sigma_px, bool intrinsics) {
  double x[6], y[6], kk[4] = {start.k.fx, start.k.fy, start.k.cx, start.k.cy};
  toParams(start.X, x);
  toParams(start.Y, y);
  std::vector<std::array<double, 6>> d(views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    d[i].fill(0.0);
    if (i < start.robot_corrections.size()) toParams(start.robot_corrections[i], d[i].data());
  }
  const bool uncertain_robot = params.robot_position_sigma_m > 0 && params.robot_rotation_sigma_rad > 0;
  ceres::Problem problem;
  const bool in_hand = params.mode == HandEyeMode::EyeInHand;
  for (size_t vi = 0; vi < views.size(); ++vi) {
    const auto& v = views[vi];
    const Transform m = chainMiddle(v, params.mode);
    for (size_t i = 0; i < v.object_points.size(); ++i)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 6, 6, 6, 4>(
                                   new ReprojectionCost(v.object_points[i], v.image_points[i], m, in_hand, sigma_px)),
                               params.huber_sigmas > 0 ? new ceres::HuberLoss(params.huber_sigmas) : nullptr, x, y,
                               d[vi].data(), kk);
    if (uncertain_robot)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RobotPrior, 6, 6>(
                                   new RobotPrior(params.robot_rotation_sigma_rad, params.robot_position_sigma_m)),
                               nullptr, d[vi].data());
    else
      problem.SetParameterBlockConstant(d[vi].data());
  }
  if (!intrinsics) problem.SetParameterBlockConstant(kk);
  ceres::Solver::Options opt;
  // The per-view corrections only couple through X, Y, K: eliminate them (Schur complement).
  opt.linear_solver_type = uncertain_robot ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
  opt.max_num_iterations = params.max_iterations;
  opt.function_tolerance = 1e-14;
  opt.gradient_tolerance = 1e-14;
  opt.parameter_tolerance = 1e-14;
  opt.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  if (!summary.IsSolutionUsable()) throwDataError("handeye", "refinement", summary.BriefReport());
  spdlog::debug("handeye: {}", summary.BriefReport());
  HandEyeFit f;
  f.X = fromParams(x);
  f.Y = fromParams(y);
  f.k = start.k;
  f.k.fx = kk[0], f.k.fy = kk[1], f.k.cx = kk[2], f.k.cy = kk[3];
  f.iterations = static_cast<int>(summary.iterations.size());
  if (!f.X.matrix().allFinite() || !f.Y.matrix().allFinite() || !std::isfinite(f.k.fx + f.k.fy + f.k.cx + f.k.cy) ||
      !(f.k.fx > 0 && f.k.fy > 0))
    throwDataError("handeye", "refinement", "the refinement diverged: " + summary.BriefReport());
  if (uncertain_robot)
    for (const auto& di : d) f.robot_corrections.push_back(fromParams(di.data()));
  if (intrinsics) {
    // How well the views determine fx and fy: the marginal covariance of K at the optimum
    // (residuals are in units of sigma_px, so the covariance is in px^2).
    ceres::Covariance::Options copt;
    copt.algorithm_type = ceres::DENSE_SVD;
    copt.null_space_rank = -1;
    ceres::Covariance cov(copt);
    std::vector<std::pair<const double*, const double*>> blocks = {{kk, kk}};
    double c[16];
    if (cov.Compute(blocks, &problem) && cov.GetCovarianceBlock(kk, kk, c))
      f.intrinsics_rel_sigma = std::max(std::sqrt(std::max(c[0], 0.0)) / kk[0], std::sqrt(std::max(c[5], 0.0)) / kk[1]);
    else
      f.intrinsics_rel_sigma = std::numeric_limits<double>::infinity();
  }
  return f;
}

}  // namespace probgrasp::calib::detail
