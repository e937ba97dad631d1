#pragma once
// The proposed per-voxel update, thesis Alg 2 / eq 43-52, in the exact order of
// THESIS-NOTES note 3. This one function is used by the TSDF integrator and by the Monte
// Carlo prior search (lib/stats), so the study measures the very update the volume runs.
//
// Units: normalized TSDF units (t and sigma^2 divided by the truncation xi, xi^2) inside
// the volume; metres in the Monte Carlo study. The function is unit-agnostic.
//
// Real is float or double, or a SIMD lane value with the arithmetic operators and its own
// maxZero found by argument-dependent lookup (core/simd_lanes.hpp: simd::Lanes), so the
// volume's vectorized row kernels run these very functions.

#include <algorithm>  // kept for the includers that relied on it

namespace probgrasp::fusion {

/// max(x, 0) as std::max(x, Real(0)) computes it: (x < 0) ? 0 : x (NaN and -0 kept).
template <typename Real>
inline Real maxZero(Real x) {
  return x < Real(0) ? Real(0) : x;
}

template <typename Real>
struct ProbabilisticState {
  Real mu = 0;      ///< estimated signed distance
  Real tau_sq = 0;  ///< estimated extra (surface-dependent) variance; signed, may go negative
  Real v = 0;       ///< variance of the tau^2 estimate
  Real W = 0;       ///< accumulated weight; estimation variance is 1/W

  static ProbabilisticState prior(Real tau0_sq, Real v0) { return {Real(0), tau0_sq, v0, Real(0)}; }
};

/// One measurement t with known sensor variance sigma_sq (Alg 2). tau^2 stays signed and
/// is clipped to >= 0 only where it enters a weight (eq 44, 52; note 3).
// t, sigma^2 in the order of Alg 2 (shared with lib/stats)
template <typename Real>
// NOLINTNEXTLINE(bugprone-easily-swappable-parameters)
inline void probabilisticUpdate(ProbabilisticState<Real>& s, Real t, Real sigma_sq) {
  const Real tau_pos = maxZero(s.tau_sq);
  const Real rho = Real(1) / (sigma_sq + tau_pos);
  s.W += rho;
  const Real alpha = rho / s.W;
  s.mu = alpha * t + (Real(1) - alpha) * s.mu;
  const Real t_star = t - s.mu;  // after the mu update
  const Real rho_sq = (tau_pos + sigma_sq) * (tau_pos + sigma_sq);
  const Real beta = s.v / (Real(2) * rho_sq + s.v);
  s.tau_sq = beta * (t_star * t_star - sigma_sq) + (Real(1) - beta) * s.tau_sq;
  // The printed order: v uses the tau^2 just updated (clipped where it enters).
  const Real tau_new = maxZero(s.tau_sq);
  const Real rho_new_sq = (tau_new + sigma_sq) * (tau_new + sigma_sq);
  s.v = Real(2) * beta * beta * rho_new_sq + (Real(1) - beta) * (Real(1) - beta) * s.v;
}

/// Eq 33-34: inverse-variance (sensor-model) fusion of t with variance sigma_sq, kept as
/// (mu, W) with W = sum of 1/sigma^2 (so the posterior variance is 1/W).
// (mu, W) the state, (t, sigma^2) the measurement, as eq 33-34 write them
template <typename Real>
// NOLINTNEXTLINE(bugprone-easily-swappable-parameters)
inline void inverseVarianceUpdate(Real& mu, Real& W, Real t, Real sigma_sq) {
  const Real w = Real(1) / sigma_sq;
  mu = (W * mu + w * t) / (W + w);
  W += w;
}

/// Eq 27-28: weighted running average with weight w.
template <typename Real>
inline void weightedAverageUpdate(Real& mu, Real& W, Real t, Real w) {
  mu = (W * mu + w * t) / (W + w);
  W += w;
}

}  // namespace probgrasp::fusion
