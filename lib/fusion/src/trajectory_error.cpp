// ATE (Horn/Umeyama alignment via Eigen::umeyama) and RPE, TUM benchmark definitions.
#include "probgrasp/fusion/trajectory_error.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "probgrasp/core/error.hpp"

namespace probgrasp::fusion {

TrajectoryError trajectoryError(const std::vector<Transform>& gt, const std::vector<Transform>& est, size_t delta) {
  if (gt.size() != est.size()) throwUsageError("trajectory", "ground truth and estimate differ in length");
  if (gt.size() < 3) throwUsageError("trajectory", "at least 3 poses are needed for the ATE alignment");
  if (delta < 1) throwUsageError("trajectory", "the RPE interval must be >= 1 frame");
  const Eigen::Index n = static_cast<Eigen::Index>(gt.size());
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (Eigen::Index i = 0; i < n; ++i) src.col(i) = est[i].translation(), dst.col(i) = gt[i].translation();
  TrajectoryError e;
  e.n = gt.size();
  e.alignment.matrix() = Eigen::umeyama(src, dst, false);  // min sum |dst - S src|^2, rigid
  double s = 0;
  for (Eigen::Index i = 0; i < n; ++i) s += (e.alignment * src.col(i) - dst.col(i)).squaredNorm();
  e.ate_rmse_m = std::sqrt(s / static_cast<double>(n));
  double st = 0, sr = 0;
  size_t m = 0;
  for (size_t i = 0; i + delta < gt.size(); ++i, ++m) {
    const Transform dq = gt[i].inverse() * gt[i + delta];
    const Transform dp = est[i].inverse() * est[i + delta];
    const Transform E = dq.inverse() * dp;
    st += E.translation().squaredNorm();
    sr += std::pow(Eigen::AngleAxisd(E.linear()).angle(), 2);
  }
  if (m > 0) e.rpe_translation_rmse_m = std::sqrt(st / m), e.rpe_rotation_rmse_rad = std::sqrt(sr / m);
  return e;
}

}  // namespace probgrasp::fusion
