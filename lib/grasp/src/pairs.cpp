// Contact pairs: eq 97-107 with the force-closure table, and the deterministic eq 11 pairs.
#include "probgrasp/grasp/pairs.hpp"

#include <algorithm>
#include <cmath>

#include "pair_grid.hpp"
#include "pair_side.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"

namespace probgrasp::grasp {
namespace {

void validate(const PairParams& p) {
  if (!(p.max_width_m > 0) || !std::isfinite(p.max_width_m)) throwUsageError("max_width_m", "must be > 0 metres");
  if (!(p.min_width_m >= 0) || !(p.min_width_m <= p.max_width_m))
    throwUsageError("min_width_m", "must be in [0, max_width_m] metres");
  if (!(p.p_threshold >= 0 && p.p_threshold < 1)) throwUsageError("p_threshold", "must be in [0, 1)");
  if (!(p.friction_angle_rad > 0 && p.friction_angle_rad < 1.5707963267948966))
    throwUsageError("friction_angle_rad", "must be in (0, pi/2) radians");
}

ContactPair makePair(size_t a, size_t b, float pa, float pb, double width) {
  ContactPair q;
  q.a = static_cast<std::uint32_t>(a);
  q.b = static_cast<std::uint32_t>(b);
  q.p_a = pa;
  q.p_b = pb;
  q.p_fc = static_cast<float>(double(pa) * double(pb));
  q.width_m = static_cast<float>(width);
  return q;
}

/// For each contact a (in parallel chunks), `visit(a, out, visited)` appends a's pairs in
/// ascending b; the chunks are concatenated in order, so the output does not depend on the
/// thread count.
template <typename Visit>
std::vector<ContactPair> perContact(size_t n, PairStats* stats, Visit&& visit) {
  const size_t grain = 64;
  const size_t chunks = (n + grain - 1) / grain;
  std::vector<std::vector<ContactPair>> parts(chunks);
  std::vector<size_t> visited(chunks, 0);
  parallelForChunks(n, grain, [&](size_t a0, size_t a1) {
    const size_t k = a0 / grain;
    for (size_t a = a0; a < a1; ++a) visit(a, parts[k], visited[k]);
  });
  std::vector<ContactPair> out;
  size_t total = 0, v = 0;
  for (size_t k = 0; k < chunks; ++k) {
    total += parts[k].size();
    v += visited[k];
  }
  out.reserve(total);
  for (const auto& part : parts) out.insert(out.end(), part.begin(), part.end());
  if (stats) {
    stats->candidates_visited = v;
    stats->kept = out.size();
  }
  return out;
}

std::vector<Eigen::Vector3d> positions(const std::vector<Contact>& c) {
  std::vector<Eigen::Vector3d> p(c.size());
  for (size_t i = 0; i < c.size(); ++i) p[i] = c[i].position;
  return p;
}

/// Cells of a sixth of the opening. bench_pairs (CPU ms for 250 / 1000 / 4000 contacts on
/// the cylinder) with opening/4: 0.18 / 2.2 / 20; /6: 0.23 / 1.9 / 15; /8: 0.33 / 2.2 / 17;
/// /12: 0.63 / 3.7 / 21. Coarser cells hand the candidate loop contacts outside the cone,
/// finer ones cost more cell tests.
double cellSize(const PairParams& p) { return p.max_width_m / 6.0; }

}  // namespace

std::vector<ContactPair> findPairsBruteForce(const std::vector<Contact>& c, const stats::FcLut& lut,
                                             const PairParams& p, PairStats* stats) {
  validate(p);
  std::vector<ContactPair> out;
  size_t visited = 0;
  for (size_t a = 0; a < c.size(); ++a) {
    const Eigen::Matrix3d Sa = c[a].gradient_var.asDiagonal();
    for (size_t b = a + 1; b < c.size(); ++b) {
      const Eigen::Vector3d line = c[a].position - c[b].position;
      const double w = line.norm();
      if (!(w >= p.min_width_m && w <= p.max_width_m)) continue;
      ++visited;
      // The reference path of lib/stats (eq 97-98 signs, eq 103 sigma_m).
      const Eigen::Matrix3d Sb = c[b].gradient_var.asDiagonal();
      const float pa = static_cast<float>(stats::contactProbability(lut, c[a].gradient, Sa, line));
      const float pb = static_cast<float>(stats::contactProbability(lut, c[b].gradient, Sb, -line));
      if (double(pa) * double(pb) > p.p_threshold) out.push_back(makePair(a, b, pa, pb, w));  // eq 107
    }
  }
  if (stats) {
    stats->candidates_visited = visited;
    stats->kept = out.size();
  }
  return out;
}

std::vector<ContactPair> findPairs(const std::vector<Contact>& c, const stats::FcLut& lut, const PairParams& p,
                                   PairStats* stats) {
  validate(p);
  std::vector<detail::Side> sides(c.size());
  const detail::SideScanStart scan(lut, p.p_threshold);
  for (size_t i = 0; i < c.size(); ++i) sides[i] = detail::makeSide(c[i], lut, p, &scan);
  const detail::PairGrid grid(positions(c), cellSize(p));
  // The partner's data in cell order: the candidate loop then reads memory in sequence.
  struct Slot {
    Eigen::Vector3d p, n;
    double cos2 = 0;  ///< cos^2 of the side's cone
    uint32_t idx = 0;
    bool possible = false;
  };
  std::vector<Slot> slots(grid.size());
  for (size_t k = 0; k < slots.size(); ++k) {
    const uint32_t i = grid.item(k);
    slots[k] = {sides[i].p, sides[i].n, sides[i].cos_alpha * sides[i].cos_alpha, i, sides[i].possible};
  }
  const detail::CellNormalCones cones(grid, sides);
  const double rho = grid.cellRadius();
  const double thr = p.p_threshold;
  const double max2 = p.max_width_m * p.max_width_m * (1 + 1e-9);
  return perContact(c.size(), stats, [&](size_t a, std::vector<ContactPair>& out, size_t& visited) {
    const detail::Side& sa = sides[a];
    if (!sa.possible) return;
    const double cos2a = sa.cos_alpha * sa.cos_alpha;
    const size_t first = out.size();
    // b must lie in the cone around -n_a: a's line p_a - p_b within alpha_a of g_a.
    grid.visitCone(
        sa.p, -sa.n, sa.cos_alpha, sa.sin_alpha, p.max_width_m,
        [&](uint32_t k0, uint32_t k1, uint32_t cell, const Eigen::Vector3d& to_cell) {
          if (cones.excludes(cell, to_cell, rho)) return;
          // A cell lists its contacts in ascending index: from the back, stop at b <= a.
          for (uint32_t k = k1; k-- > k0;) {
            const Slot& sb = slots[k];
            if (sb.idx <= a) break;
            if (!sb.possible) continue;
            const Eigen::Vector3d line = sa.p - sb.p;
            const double d2 = line.squaredNorm();
            if (d2 > max2) continue;
            // Cone pre-tests on both sides without a square root (each cone has a margin).
            const double ta = sa.n.dot(line), tb = -sb.n.dot(line);
            if (ta <= 0 || ta * ta < cos2a * d2 || tb <= 0 || tb * tb < sb.cos2 * d2) continue;
            const double w = line.norm();
            if (!(w >= p.min_width_m && w <= p.max_width_m)) continue;
            ++visited;
            const float pa = detail::sideProbability(lut, sa, line, w);
            if (!(pa > thr)) continue;  // single side: P_fc <= p_a
            const float pb = detail::sideProbability(lut, sides[sb.idx], -line, w);
            if (!(pb > thr)) continue;
            if (double(pa) * double(pb) > thr) out.push_back(makePair(a, sb.idx, pa, pb, w));
          }
        },
        static_cast<int64_t>(a));
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
              [](const ContactPair& x, const ContactPair& y) { return x.b < y.b; });
  });
}

std::vector<ContactPair> findAntipodalPairs(const std::vector<Contact>& c, const PairParams& p, PairStats* stats) {
  validate(p);
  const double cf = std::cos(p.friction_angle_rad);
  const double alpha = p.friction_angle_rad + 1e-6;
  const detail::PairGrid grid(positions(c), cellSize(p));
  return perContact(c.size(), stats, [&](size_t a, std::vector<ContactPair>& out, size_t& visited) {
    const Contact& ca = c[a];
    const size_t first = out.size();
    grid.visitCone(ca.position, -ca.normal, alpha, p.max_width_m, [&](uint32_t k0, uint32_t k1) {
      for (uint32_t k = k0; k < k1; ++k) {
        const uint32_t b = grid.item(k);
        if (b <= a) continue;
        const Contact& cb = c[b];
        const Eigen::Vector3d line = ca.position - cb.position;
        const double w = line.norm();
        if (!(w >= p.min_width_m && w <= p.max_width_m) || !(w > 0)) continue;
        ++visited;
        // eq 11: each normal within theta_f of the line pointing away from the other contact.
        if (ca.normal.dot(line) / w > cf && cb.normal.dot(-line) / w > cf) out.push_back(makePair(a, b, 1.f, 1.f, w));
      }
    });
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
              [](const ContactPair& x, const ContactPair& y) { return x.b < y.b; });
  });
}

}  // namespace probgrasp::grasp
