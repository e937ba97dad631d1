#pragma once
// Private to pairs*.cpp: one contact's side of eq 98 with everything that does not depend
// on the partner precomputed. side() performs the same floating-point operations as
// stats::contactProbability (diagonal covariance branch), so its values are bit-identical
// and the accelerated search returns exactly the brute-force pairs.
#include <algorithm>
#include <cmath>
#include <vector>

#include "probgrasp/grasp/pairs.hpp"
#include "probgrasp/stats/fc_lut.hpp"

namespace probgrasp::grasp::detail {

/// How far below p_threshold a node may lie and still widen a side's cone (absorbs rounding
/// in the interpolation, so the cone stays conservative).
constexpr double kConeMargin = 1e-5;

struct Side {
  Eigen::Vector3d p, g, n;  ///< position, gradient mean, unit gradient
  double gn = 0;            ///< ||mu_g||
  double ratio = 0;         ///< ||mu_g|| / sigma_m (eq 103), clamped by FcLut::clampRatio
  bool possible = false;    ///< some direction gives a probability above the threshold
  double alpha = 0;         ///< angle(g, line) beyond which the probability is <= threshold
  double cos_alpha = 1, sin_alpha = 0;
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
inline Side makeSideBasic(const Contact& c, const stats::FcLut& lut, const PairParams& /*pp*/) {
  Side s;
  s.p = c.position;
  s.g = c.gradient;
  s.gn = c.gradient.norm();
  s.n = s.gn > 0 ? Eigen::Vector3d(c.gradient / s.gn) : Eigen::Vector3d::Zero();
  const double var_m = c.gradient_var.maxCoeff();
  const double ratio = var_m > 0.0 ? s.gn / std::sqrt(var_m) : (var_m == 0.0 ? HUGE_VAL : std::nan(""));
  s.ratio = lut.clampRatio(ratio);
  return s;
}

/// Where makeSide's downward scan over the angle nodes may start, per ratio column: the
/// look-up at angle node i and ratio r is a convex combination of the nodes at angles
/// i - 1 .. i + 1 and of the two ratio columns around r (or the ratio -> 0 limit and the
/// first column), so above the largest node index whose value exceeds the threshold (less
/// a margin far above rounding) plus one, no look-up can exceed the threshold.
class SideScanStart {
 public:
  SideScanStart(const stats::FcLut& lut, double p_threshold) : lut_(&lut) {
    const auto& q = lut.params();
    const double t = p_threshold - kConeMargin - 1e-6;
    last_.assign(static_cast<size_t>(q.n_ratio), -1);
    for (int j = 0; j < q.n_ratio; ++j)
      for (int i = q.n_angle - 1; i >= 0; --i)
        if (double(lut.node(i, j)) > t) {
          last_[static_cast<size_t>(j)] = i;
          break;
        }
    zero_ = double(lut.zeroRatioLimit()) > t ? q.n_angle - 1 : -1;
  }
  /// The first node index to test for this ratio (n_angle - 1 when in doubt).
  int start(double ratio) const {
    const auto& q = lut_->params();
    if (!(ratio > 0.0 && ratio <= q.ratio_max)) return q.n_angle - 1;  // look-ups give 0; keep the scan
    // The look-up mixes columns j and j + 1; one more on either side absorbs rounding in
    // the table's index computation. Below the first column it mixes in the zero limit.
    const int j = static_cast<int>(ratio * q.n_ratio / q.ratio_max) - 1;
    int last = j <= 0 ? zero_ : -1;
    for (int k = std::max(0, j - 1); k <= std::min(q.n_ratio - 1, j + 2); ++k) last = std::max(last, last_[size_t(k)]);
    return std::min(q.n_angle - 1, last + 1);
  }

 private:
  const stats::FcLut* lut_;
  std::vector<int> last_;
  int zero_ = -1;
};

inline Side makeSide(const Contact& c, const stats::FcLut& lut, const PairParams& pp,
                     const SideScanStart* scan = nullptr) {
  Side s = makeSideBasic(c, lut, pp);
  if (!(s.gn > 0.0)) return s;
  const int na = lut.params().n_angle;
  int last = -1;
  for (int i = scan ? scan->start(s.ratio) : na - 1; i >= 0; --i)
    if (double(lut.probability(lut.angleAt(i), s.ratio)) > pp.p_threshold - kConeMargin) {
      last = i;
      break;
    }
  if (last < 0) return s;
  s.possible = true;
  s.alpha = lut.angleAt(std::min(last + 1, na - 1)) + 1e-6;
  s.cos_alpha = std::cos(s.alpha);
  s.sin_alpha = std::sin(s.alpha);
  return s;
}

/// Per non-empty grid cell, a bound on its contacts' b-side cones: the normalized mean m of
/// the unit gradients of its possible sides, gamma = the largest angle(m, n_b) plus the
/// largest alpha_b. A partner b of a (the pair's b-side test: angle(n_b, p_b - p_a) <=
/// alpha_b) in a cell whose points a sees within beta = asin(rho / |c - p_a|) of the
/// direction to the centre c needs angle(m, c - p_a) <= gamma + beta (triangle inequality
/// on the sphere). excludes() says when that fails, so no contact of the cell can pass.
class CellNormalCones {
 public:
  template <typename Grid>
  CellNormalCones(const Grid& grid, const std::vector<Side>& sides) {
    const size_t n = grid.occupiedCells();
    m_.resize(n);
    cos_g_.assign(n, -2.0);
    sin_g_.assign(n, 0.0);
    for (size_t o = 0; o < n; ++o) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double alpha = 0;
      bool any = false;
      for (uint32_t k = grid.cellBegin(o); k < grid.cellEnd(o); ++k) {
        const Side& s = sides[grid.item(k)];
        if (!s.possible) continue;
        sum += s.n;
        alpha = std::max(alpha, s.alpha);
        any = true;
      }
      if (!any) {
        cos_g_[o] = 2.0;  // nothing possible here: always excluded
        continue;
      }
      if (!(sum.norm() > 1e-6)) continue;  // normals cancel: no bound (never excluded)
      m_[o] = sum.normalized();
      double min_dot = 1.0;
      for (uint32_t k = grid.cellBegin(o); k < grid.cellEnd(o); ++k) {
        const Side& s = sides[grid.item(k)];
        if (s.possible) min_dot = std::min(min_dot, m_[o].dot(s.n));
      }
      // A margin far above rounding keeps the bound conservative.
      const double gamma = std::acos(std::clamp(min_dot, -1.0, 1.0)) + alpha + 1e-7;
      if (gamma >= 1.5707963267948966) continue;  // too wide to bound (gamma + beta may pass pi)
      cos_g_[o] = std::cos(gamma);
      sin_g_[o] = std::sin(gamma);
    }
  }

  /// True when no contact of cell `o` can be a's partner; `to_cell` = centre - p_a.
  bool excludes(uint32_t o, const Eigen::Vector3d& to_cell, double rho) const {
    const double cg = cos_g_[o];
    if (cg > 1.0) return true;
    if (cg < -1.0) return false;
    const double d2 = to_cell.squaredNorm();
    if (!(d2 > rho * rho * (1 + 1e-6))) return false;  // a inside or next to the cell
    const double d = std::sqrt(d2), sb = rho / d, cb = std::sqrt(1.0 - sb * sb);
    // cos(gamma + beta), both angles in [0, pi/2]
    const double bound = cg * cb - sin_g_[o] * sb;
    return m_[o].dot(to_cell) < (bound - 1e-9) * d;
  }

 private:
  std::vector<Eigen::Vector3d> m_;
  std::vector<double> cos_g_, sin_g_;  ///< cos_g_ > 1: exclude always; < -1: never
};

}  // namespace probgrasp::grasp::detail
