// The largest P_fc over all pairs within the opening (pairs.hpp, bestPairProbability): a
// branch-and-bound over the contacts that uses the running best as its rejection
// threshold, so the search narrows as the best rises.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "pair_grid.hpp"
#include "pair_side.hpp"
#include "probgrasp/grasp/pairs.hpp"

namespace probgrasp::grasp {
namespace {

// An upper bound of a side's probability over every direction: the bilinear look-up is a
// convex combination of four nodes in the ratio columns j and j + 1 (or the ratio -> 0
// limit and column 0), so it is at most the larger column maximum. A small margin covers
// the rounding of the interpolation.
class SideBound {
 public:
  explicit SideBound(const stats::FcLut& lut) : lut_(lut) {
    const int na = lut.params().n_angle, nr = lut.params().n_ratio;
    colmax_.assign(static_cast<size_t>(nr), 0.f);
    for (int i = 0; i < na; ++i)
      for (int j = 0; j < nr; ++j) colmax_[size_t(j)] = std::max(colmax_[size_t(j)], lut.node(i, j));
  }
  double operator()(const detail::Side& s) const {
    const stats::FcLutParams& p = lut_.params();
    if (!(s.gn > 0.0) || !(s.ratio > 0.0 && s.ratio <= p.ratio_max)) return 0.0;
    // The look-up's own column index may differ by rounding: take one column more on
    // each side (and the ratio -> 0 limit near the first node).
    const double fr = s.ratio * p.n_ratio / p.ratio_max - 1.0;
    const int j = static_cast<int>(std::floor(fr));
    double m = fr < 0.5 ? lut_.zeroRatioLimit() : 0.0;
    for (int c = std::max(0, j - 1); c <= std::min(p.n_ratio - 1, j + 2); ++c)
      m = std::max(m, double(colmax_[size_t(c)]));
    return m + 1e-6;
  }

 private:
  const stats::FcLut& lut_;
  std::vector<float> colmax_;
};

}  // namespace

float bestPairProbabilityBruteForce(const std::vector<Contact>& c, const stats::FcLut& lut, const PairParams& p) {
  PairParams all = p;
  all.p_threshold = 0.0;
  float best = 0.f;
  for (const ContactPair& q : findPairsBruteForce(c, lut, all)) best = std::max(best, q.p_fc);
  return best;
}

float bestPairProbability(const std::vector<Contact>& c, const stats::FcLut& lut, const PairParams& p, float at_least) {
  PairParams all = p;
  all.p_threshold = 0.0;
  findPairs({}, lut, all);  // validates the parameters (throws like findPairs)
  float best = std::max(at_least, 0.f);
  const size_t n = c.size();
  if (n < 2) return best;
  std::vector<detail::Side> sides(n);
  for (size_t i = 0; i < n; ++i) sides[i] = detail::makeSideBasic(c[i], lut, p);
  const SideBound bound(lut);
  std::vector<double> u(n);
  for (size_t i = 0; i < n; ++i) u[i] = bound(sides[i]);
  // Contacts by decreasing bound u: P_fc = p_a p_b <= u_a u_b. A pair is found from
  // whichever of its contacts comes first; the partners still to come have u_b <= u_a, so
  // the search ends at the first contact with u_a^2 <= best, a partner needs u_a u_b > best,
  // and a's own side must exceed best / u_a (its cone) and best / u_b (per partner).
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) { return u[x] > u[y]; });
  std::vector<Eigen::Vector3d> pos(n);
  for (size_t i = 0; i < n; ++i) pos[i] = c[i].position;
  const detail::PairGrid grid(pos, p.max_width_m / 6.0);
  std::vector<char> done(n, 0);
  const double max2 = p.max_width_m * p.max_width_m * (1 + 1e-9);
  for (const uint32_t a : order) {
    if (!(u[a] * u[a] > best)) break;
    done[a] = 1;
    // a's cone for the current best: beyond it a's side is <= best / u_a, so the pair
    // cannot beat the best.
    PairParams pa_params = all;
    pa_params.p_threshold = std::min(double(best) / u[a], 0.999999);
    const detail::Side sa = detail::makeSide(c[a], lut, pa_params);
    if (!sa.possible) continue;
    const double cos2a = sa.cos_alpha * sa.cos_alpha;
    grid.visitCone(sa.p, -sa.n, sa.cos_alpha, sa.sin_alpha, p.max_width_m, [&](uint32_t k0, uint32_t k1) {
      for (uint32_t k = k0; k < k1; ++k) {
        const uint32_t b = grid.item(k);
        if (done[b] || !(u[a] * u[b] > best)) continue;
        const Eigen::Vector3d line = sa.p - sides[b].p;
        const double d2 = line.squaredNorm();
        if (d2 > max2) continue;
        const double ta = sa.n.dot(line);
        if (ta <= 0 || ta * ta < cos2a * d2) continue;
        const double w = line.norm();
        if (!(w >= p.min_width_m && w <= p.max_width_m)) continue;
        // The same operations as findPairs (each side's line points away from the partner).
        const float pa = detail::sideProbability(lut, sa, line, w);
        if (!(double(pa) * u[b] > best)) continue;
        const float pb = detail::sideProbability(lut, sides[b], -line, w);
        if (!(double(pa) * double(pb) > best)) continue;
        const float q = static_cast<float>(double(pa) * double(pb));
        if (q > best) best = q;
      }
    });
  }
  return best;
}

}  // namespace probgrasp::grasp
