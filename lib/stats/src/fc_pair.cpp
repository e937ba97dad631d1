// Force-closure probability of a contact pair: eq 97-98 with the simplification of eq 103.
#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "probgrasp/stats/fc_lut.hpp"

namespace probgrasp::stats {

double contactProbability(const FcLut& lut, const Eigen::Vector3d& mu_g, const Eigen::Matrix3d& Sigma_g,
                          const Eigen::Vector3d& d) {
  const double gn = mu_g.norm(), dn = d.norm();
  if (!(gn > 0.0) || !(dn > 0.0)) return 0.0;
  // eq 103: sigma_m^2 = the largest variance. Eq 92 gives a diagonal covariance: its
  // largest diagonal entry; a full covariance: its largest eigenvalue.
  double var_m;
  const bool diagonal = Sigma_g(0, 1) == 0.0 && Sigma_g(0, 2) == 0.0 && Sigma_g(1, 2) == 0.0 && Sigma_g(1, 0) == 0.0 &&
                        Sigma_g(2, 0) == 0.0 && Sigma_g(2, 1) == 0.0;
  if (diagonal) {
    var_m = Sigma_g.diagonal().maxCoeff();
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(Sigma_g, Eigen::EigenvaluesOnly);
    var_m = es.eigenvalues().maxCoeff();
  }
  const double c = std::clamp(mu_g.dot(d) / (gn * dn), -1.0, 1.0);
  // var_m == 0 (no spread) is an infinite ratio (clamped by the look-up); a negative
  // variance is not a covariance: NaN, which reads 0.
  const double ratio = var_m > 0.0 ? gn / std::sqrt(var_m) : (var_m == 0.0 ? HUGE_VAL : std::nan(""));
  return lut.probability(std::acos(c), ratio);
}

double pForceClosure(const FcLut& lut, const Eigen::Vector3d& p1, const Eigen::Vector3d& g1,
                     const Eigen::Matrix3d& Sigma1, const Eigen::Vector3d& p2, const Eigen::Vector3d& g2,
                     const Eigen::Matrix3d& Sigma2) {
  const Eigen::Vector3d line = p1 - p2;  // points away from contact 2 at contact 1
  const double a = contactProbability(lut, g1, Sigma1, line);
  if (a == 0.0) return 0.0;
  return a * contactProbability(lut, g2, Sigma2, -line);
}

}  // namespace probgrasp::stats
