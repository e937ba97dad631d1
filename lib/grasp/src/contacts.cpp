// Contact candidates: zero crossings with a Gaussian gradient (thesis eq 91-94, note 15),
// then the filters box / semi-horizontal (eq 95) / mesh neighbours (eq 96).
#include "probgrasp/grasp/contacts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "contact_crossings.hpp"
#include "probgrasp/core/parallel.hpp"

namespace probgrasp::grasp {
namespace detail {
namespace {

/// The block being scanned: its voxels are read without a block-table look-up.
struct BlockView {
  Eigen::Vector3i base = Eigen::Vector3i::Zero();  ///< voxel coordinates of its corner
  const float* mu = nullptr;
  const float* W = nullptr;
};

/// Measured voxels only (W > 0, mu finite), as fusion::extractSurface reads them.
struct Reader {
  const fusion::TsdfVolume& vol;
  Eigen::Vector3i dims;
  BlockView here;  ///< the scanned block (the same values as the table look-up would give)
  bool get(const Eigen::Vector3i& ijk, float& mu, float& W) const {
    const Eigen::Vector3i l = ijk - here.base;
    if (here.mu && static_cast<unsigned>(l.x()) < unsigned(fusion::kBlockSide) &&
        static_cast<unsigned>(l.y()) < unsigned(fusion::kBlockSide) &&
        static_cast<unsigned>(l.z()) < unsigned(fusion::kBlockSide)) {
      const int off = fusion::voxelOffset(l.x(), l.y(), l.z());
      mu = here.mu[off];
      W = here.W[off];
      return W > 0.f && std::isfinite(mu);
    }
    return getFromTable(ijk, mu, W);
  }
  bool getFromTable(const Eigen::Vector3i& ijk, float& mu, float& W) const {
    if ((ijk.array() < 0).any() || (ijk.array() >= dims.array()).any()) return false;
    const int32_t id = vol.blockId(Eigen::Vector3i(ijk.x() >> 3, ijk.y() >> 3, ijk.z() >> 3));
    if (id < 0) return false;
    const int off = fusion::voxelOffset(ijk.x() & 7, ijk.y() & 7, ijk.z() & 7);
    mu = vol.channel(id, 0)[off];
    W = vol.channel(id, 1)[off];
    return W > 0.f && std::isfinite(mu);
  }

  /// Eq 91-92 at a measured voxel (mu0, W0): per axis mu_p - mu_n with variance
  /// 1/W_p + 1/W_n; with one neighbour missing, twice the one-sided difference (the
  /// central difference spans two voxels) and the variance of that doubled difference,
  /// 4 (1/W_nb + 1/W0). False when an axis has neither neighbour measured.
  bool gradient(const Eigen::Vector3i& ijk, float mu0, float W0, Eigen::Vector3d& g, Eigen::Vector3d& var) const {
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3i e = Eigen::Vector3i::Zero();
      e[a] = 1;
      float mp, wp, mm, wm;
      const bool hp = get(ijk + e, mp, wp), hm = get(ijk - e, mm, wm);
      if (hp && hm) {
        g[a] = double(mp) - double(mm);
        var[a] = 1.0 / wp + 1.0 / wm;
      } else if (hp) {
        g[a] = 2.0 * (double(mp) - double(mu0));
        var[a] = 4.0 * (1.0 / wp + 1.0 / W0);
      } else if (hm) {
        g[a] = 2.0 * (double(mu0) - double(mm));
        var[a] = 4.0 * (1.0 / wm + 1.0 / W0);
      } else {
        return false;
      }
    }
    return true;
  }
};

/// Range [lo, hi] of block coordinates that can hold the lower voxel of a crossing inside box.
bool blockRange(const fusion::TsdfVolume& vol, const Eigen::AlignedBox3d& box, Eigen::Vector3i& lo,
                Eigen::Vector3i& hi) {
  if (box.isEmpty()) return false;
  const Eigen::Vector3i bd = vol.blockDims();
  for (int a = 0; a < 3; ++a) {
    // The crossing lies between the centres of voxels i and i + 1 along its axis.
    const double v0 = std::floor((box.min()[a] - vol.origin()[a]) / vol.voxelSize() - 0.5) - 1;
    const double v1 = std::floor((box.max()[a] - vol.origin()[a]) / vol.voxelSize() - 0.5) + 1;
    const double b0 = std::floor(std::clamp(v0, -8.0, 8.0 * bd[a] + 8) / fusion::kBlockSide);
    const double b1 = std::floor(std::clamp(v1, -8.0, 8.0 * bd[a] + 8) / fusion::kBlockSide);
    lo[a] = static_cast<int>(std::max(b0, 0.0));
    hi[a] = static_cast<int>(std::min(b1, double(bd[a] - 1)));
    if (lo[a] > hi[a]) return false;
  }
  return true;
}

}  // namespace

ThresholdRule ThresholdRule::of(const fusion::FusionParams& fp, bool apply) {
  ThresholdRule r;
  if (!apply) return r;
  if (fusion::usesSigmaThreshold(fp.variant)) {
    const double s = fp.sigma_threshold;
    r.w_min = s > 0 ? 1.0 / (s * s) : std::numeric_limits<double>::infinity();
  } else {
    r.w_min = fp.weight_threshold;
    r.strict = false;
  }
  return r;
}

std::vector<Crossing> findCrossings(const fusion::TsdfVolume& vol, const ThresholdRule& rule,
                                    const Eigen::AlignedBox3d& box) {
  Eigen::Vector3i blo, bhi;
  if (!blockRange(vol, box, blo, bhi)) return {};
  std::vector<int32_t> ids;
  for (int32_t id : vol.sortedBlockIds()) {
    const Eigen::Vector3i& bc = vol.blockCoord(id);
    if ((bc.array() >= blo.array()).all() && (bc.array() <= bhi.array()).all()) ids.push_back(id);
  }
  const size_t grain = 8;
  std::vector<std::vector<Crossing>> parts((ids.size() + grain - 1) / grain);
  parallelForChunks(ids.size(), grain, [&](size_t b0, size_t b1) {
    std::vector<Crossing>& out = parts[b0 / grain];
    Reader rd{vol, vol.voxelDims(), {}};
    for (size_t b = b0; b < b1; ++b) {
      const int32_t id = ids[b];
      const Eigen::Vector3i base = vol.blockCoord(id) * fusion::kBlockSide;
      const float* mu = vol.channel(id, 0);
      const float* W = vol.channel(id, 1);
      rd.here = {base, mu, W};
      for (int z = 0; z < fusion::kBlockSide; ++z)
        for (int y = 0; y < fusion::kBlockSide; ++y)
          for (int x = 0; x < fusion::kBlockSide; ++x) {
            const int off = fusion::voxelOffset(x, y, z);
            const float m1 = mu[off], w1 = W[off];
            if (!(w1 > 0.f) || !std::isfinite(m1) || !rule.accept(w1)) continue;
            const Eigen::Vector3i i1 = base + Eigen::Vector3i(x, y, z);
            for (int a = 0; a < 3; ++a) {
              Eigen::Vector3i i2 = i1;
              i2[a] += 1;
              float m2, w2;
              if (!rd.get(i2, m2, w2) || !rule.accept(w2)) continue;
              if (!(m1 * m2 < 0.f)) continue;  // eq 53 / note 5: sign change
              // eq 54 weights; note 15: the gradient uses the same ones (b1 = 1 - s).
              const double a1 = std::abs(m1), a2 = std::abs(m2);
              const double b1w = a2 / (a1 + a2), b2w = a1 / (a1 + a2);
              const Eigen::Vector3d pos = b1w * vol.voxelCenter(i1) + b2w * vol.voxelCenter(i2);
              if (!box.contains(pos)) continue;
              Crossing c;
              c.contact.position = pos;
              c.contact.voxel = i1;
              c.contact.axis = a;
              c.contact.sigma_p = std::sqrt(1.0 / std::min(w1, w2));  // note 5
              Eigen::Vector3d g1, v1, g2, v2;
              if (rd.gradient(i1, m1, w1, g1, v1) && rd.gradient(i2, m2, w2, g2, v2)) {
                c.contact.gradient = b1w * g1 + b2w * g2;      // eq 93 mean
                c.contact.gradient_var = b1w * v1 + b2w * v2;  // eq 93, printed (conservative) covariance
                const double gn = c.contact.gradient.norm();
                c.usable = gn > 0.0 && std::isfinite(gn);
                if (c.usable) c.contact.normal = c.contact.gradient / gn;
              }
              out.push_back(c);
            }
          }
    }
  });
  std::vector<Crossing> all;
  size_t n = 0;
  for (const auto& part : parts) n += part.size();
  all.reserve(n);
  for (auto& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

}  // namespace detail

nlohmann::json ContactStats::toJson() const {
  return {{"crossings", crossings},
          {"rejected_gradient", rejected_gradient},
          {"rejected_up", rejected_up},
          {"rejected_neighbours", rejected_neighbours},
          {"kept", kept}};
}

ContactSet extractContacts(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp,
                           const Eigen::AlignedBox3d& box, const ContactParams& p) {
  const std::vector<detail::Crossing> crossings =
      detail::findCrossings(vol, detail::ThresholdRule::of(fp, p.apply_threshold), box);
  ContactSet out;
  out.stats.crossings = crossings.size();
  detail::NeighbourAngles nb;
  if (p.neighbour_consistency)
    nb = p.neighbours_from_mesh ? detail::meshNeighbourAngles(vol, fp, p.apply_threshold, crossings)
                                : detail::meshNeighbourAnglesFromCases(vol, fp, p.apply_threshold, crossings);
  const Eigen::Vector3d up = p.up.normalized();
  const double cos_n = std::cos(p.theta_n_rad);
  for (size_t i = 0; i < crossings.size(); ++i) {
    const detail::Crossing& c = crossings[i];
    if (!c.usable) {
      ++out.stats.rejected_gradient;
      continue;
    }
    // eq 95: angle(up, g) > theta_up keeps sides and undersides, drops tops.
    if (p.semi_horizontal && !(std::acos(std::clamp(up.dot(c.contact.normal), -1.0, 1.0)) > p.theta_up_rad)) {
      ++out.stats.rejected_up;
      continue;
    }
    // eq 96: the largest angle to a mesh neighbour <= theta_n; no neighbour = unverified.
    if (p.neighbour_consistency && (!nb.has_neighbour[i] || nb.min_cos[i] < cos_n)) {
      ++out.stats.rejected_neighbours;
      continue;
    }
    out.contacts.push_back(c.contact);
  }
  out.stats.kept = out.contacts.size();
  return out;
}

}  // namespace probgrasp::grasp
