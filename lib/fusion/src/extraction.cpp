// Surface extraction, thesis eq 53-54 with THESIS-NOTES note 5.
#include <cmath>
#include <limits>

#include "probgrasp/core/parallel.hpp"
#include "probgrasp/fusion/fusion.hpp"

namespace probgrasp::fusion {
namespace {

struct Reader {
  const TsdfVolume& vol;
  Eigen::Vector3i dims;
  /// mu and W of voxel (i, j, k); false when outside, unallocated, unknown or free.
  bool get(const Eigen::Vector3i& ijk, float& mu, float& W) const {
    if ((ijk.array() < 0).any() || (ijk.array() >= dims.array()).any()) return false;
    const Eigen::Vector3i bc(ijk.x() >> 3, ijk.y() >> 3, ijk.z() >> 3);
    const int32_t id = vol.blockId(bc);
    if (id < 0) return false;
    const int off = voxelOffset(ijk.x() & 7, ijk.y() & 7, ijk.z() & 7);
    mu = vol.channel(id, 0)[off];
    W = vol.channel(id, 1)[off];
    return W > 0.f && std::isfinite(mu);
  }
  /// TSDF gradient at a measured voxel: central differences, one-sided at gaps.
  Eigen::Vector3f gradient(const Eigen::Vector3i& ijk, float mu0) const {
    Eigen::Vector3f g = Eigen::Vector3f::Zero();
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3i e = Eigen::Vector3i::Zero();
      e[a] = 1;
      float mp, wp, mm, wm;
      const bool hp = get(ijk + e, mp, wp), hm = get(ijk - e, mm, wm);
      if (hp && hm)
        g[a] = 0.5f * (mp - mm);
      else if (hp)
        g[a] = mp - mu0;
      else if (hm)
        g[a] = mu0 - mm;
    }
    return g;
  }
};

}  // namespace

std::vector<SurfacePoint> extractSurface(const TsdfVolume& vol, Variant variant, const FusionParams& fp,
                                         const ExtractionParams& p) {
  // Per-voxel acceptance: sigma_i = sqrt(1/W_i) < sigma_thr  <=>  W_i > 1/sigma_thr^2.
  double w_min = 0;
  bool strict = true;
  if (p.apply_threshold) {
    if (usesSigmaThreshold(variant)) {
      const double s = fp.sigma_threshold;
      w_min = s > 0 ? 1.0 / (s * s) : std::numeric_limits<double>::infinity();
    } else {
      w_min = fp.weight_threshold;
      strict = false;
    }
  }
  auto accept = [&](float W) { return strict ? double(W) > w_min : double(W) >= w_min; };

  const Reader rd{vol, vol.voxelDims()};
  const std::vector<int32_t> ids = vol.sortedBlockIds();
  const size_t grain = 16;
  std::vector<std::vector<SurfacePoint>> parts((ids.size() + grain - 1) / grain);
  parallelForChunks(ids.size(), grain, [&](size_t b0, size_t b1) {
    std::vector<SurfacePoint>& out = parts[b0 / grain];
    for (size_t b = b0; b < b1; ++b) {
      const int32_t id = ids[b];
      const Eigen::Vector3i base = vol.blockCoord(id) * kBlockSide;
      const float* mu = vol.channel(id, 0);
      const float* W = vol.channel(id, 1);
      for (int z = 0; z < kBlockSide; ++z)
        for (int y = 0; y < kBlockSide; ++y)
          for (int x = 0; x < kBlockSide; ++x) {
            const int off = voxelOffset(x, y, z);
            const float m1 = mu[off], w1 = W[off];
            if (!(w1 > 0.f) || !std::isfinite(m1) || !accept(w1)) continue;
            const Eigen::Vector3i i1 = base + Eigen::Vector3i(x, y, z);
            for (int a = 0; a < 3; ++a) {
              Eigen::Vector3i i2 = i1;
              i2[a] += 1;
              float m2, w2;
              if (!rd.get(i2, m2, w2) || !accept(w2)) continue;
              if (!(m1 * m2 < 0.f)) continue;  // eq 53 / note 5: sign change
              const Eigen::Vector3d p1 = vol.voxelCenter(i1), p2 = vol.voxelCenter(i2);
              const double a1 = std::abs(m1), a2 = std::abs(m2);
              // eq 54: p = |mu1|/(|mu1|+|mu2|) p2 + |mu2|/(|mu1|+|mu2|) p1
              const double b1w = a2 / (a1 + a2), b2w = a1 / (a1 + a2);
              const Eigen::Vector3d pos = b1w * p1 + b2w * p2;
              if (p.crop && !p.crop->contains(pos)) continue;
              const Eigen::Vector3f g = float(b1w) * rd.gradient(i1, m1) + float(b2w) * rd.gradient(i2, m2);
              SurfacePoint sp;
              sp.position = pos.cast<float>();
              const float gn = g.norm();
              sp.normal = gn > 0.f ? Eigen::Vector3f(g / gn) : Eigen::Vector3f::Zero();
              sp.weight = std::min(w1, w2);
              sp.sigma = std::sqrt(1.f / sp.weight);  // note 5: sigma_p^2 = 1/min(W1, W2)
              sp.w1 = w1;
              sp.w2 = w2;
              out.push_back(sp);
            }
          }
    }
  });
  std::vector<SurfacePoint> all;
  size_t n = 0;
  for (const auto& part : parts) n += part.size();
  all.reserve(n);
  for (const auto& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

}  // namespace probgrasp::fusion
