#pragma once
// Private to pairs*.cpp: one contact's side of eq 98 with everything that does not depend
// on the partner precomputed. side() performs the same floating-point operations as
// stats::contactProbability (diagonal covariance branch), so its values are bit-identical
// and the accelerated search returns exactly the brute-force pairs.
#include <algorithm>
#include <cmath>

#include "probgrasp/grasp/pairs.hpp"
#include "probgrasp/stats/fc_lut.hpp"

namespace probgrasp::grasp::detail {

struct Side {
  Eigen::Vector3d p, g, n;  ///< position, gradient mean, unit gradient
  double gn = 0;            ///< ||mu_g||
  double ratio = 0;         ///< ||mu_g|| / sigma_m (eq 103), clamped per RatioAboveGrid
  bool possible = false;    ///< some direction gives a probability above the threshold
  double alpha = 0;         ///< angle(g, line) beyond which the probability is <= threshold
  double cos_alpha = 1;
};

/// Probability that the contact's gradient lies in the friction cone around d (||d|| = dn).
inline float sideProbability(const stats::FcLut& lut, const Side& s, const Eigen::Vector3d& d, double dn) {
  if (!(s.gn > 0.0) || !(dn > 0.0)) return 0.f;
  const double c = std::clamp(s.g.dot(d) / (s.gn * dn), -1.0, 1.0);
  return lut.probability(std::acos(c), s.ratio);
}

/// For fixed ratio the bilinear table is piecewise linear in the angle between angle nodes,
/// so the largest node index i whose value exceeds the threshold bounds the cone: beyond
/// node i + 1 no value can exceed it. A small margin absorbs rounding in the interpolation.
/// The partner-independent part of a side (position, gradient, ||mu_g||, ratio), without
/// the cone (possible = false, alpha = 0).
inline Side makeSideBasic(const Contact& c, const stats::FcLut& lut, const PairParams& pp) {
  Side s;
  s.p = c.position;
  s.g = c.gradient;
  s.gn = c.gradient.norm();
  s.n = s.gn > 0 ? Eigen::Vector3d(c.gradient / s.gn) : Eigen::Vector3d::Zero();
  const double var_m = c.gradient_var.maxCoeff();
  double ratio = var_m > 0.0 ? s.gn / std::sqrt(var_m) : (var_m == 0.0 ? HUGE_VAL : std::nan(""));
  if (pp.above_grid == stats::RatioAboveGrid::Clamp && ratio > lut.params().ratio_max) ratio = lut.params().ratio_max;
  s.ratio = ratio;
  return s;
}

inline Side makeSide(const Contact& c, const stats::FcLut& lut, const PairParams& pp) {
  Side s = makeSideBasic(c, lut, pp);
  if (!(s.gn > 0.0)) return s;
  const int na = lut.params().n_angle;
  int last = -1;
  for (int i = na - 1; i >= 0; --i)
    if (double(lut.probability(lut.angleAt(i), s.ratio)) > pp.p_threshold - 1e-5) {
      last = i;
      break;
    }
  if (last < 0) return s;
  s.possible = true;
  s.alpha = lut.angleAt(std::min(last + 1, na - 1)) + 1e-6;
  s.cos_alpha = std::cos(s.alpha);
  return s;
}

}  // namespace probgrasp::grasp::detail
