// Ray casting (raycast.hpp). Each pixel's ray is sampled on the lattice s_k = s_start + k
// step (step = step_voxels voxels along the ray); a sample is valid when all 8 trilinear
// neighbours are measured (W > min_weight, mu finite), and the first valid + sample
// followed by a valid - sample is the surface (linear interpolation between the two).
//
// Speed without changing that definition: a sample can only be valid when the voxel that
// contains it is measured (it is one of its 8 neighbours), so samples whose block is
// unallocated or holds no measured voxel at all are skipped a whole block - or a whole
// empty 4^3 / 16^3-block cell - at a time (jumping along the same lattice, so the samples
// that are evaluated are exactly those of the plain march), and a sample first looks at
// its containing voxel before it reads the other seven. Voxels are read straight from the block table.
// A per-pixel window (near_image / far_image) starts the lattice at its near end.
#include "probgrasp/fusion/raycast.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"

namespace probgrasp::fusion {
namespace {

/// Read-only voxel access without std::optional: mu and W channels per block.
class VoxelReader {
 public:
  VoxelReader(const TsdfVolume& vol, double min_w) : vol_(vol), min_w_d_(min_w) {
    dims_ = vol.voxelDims();
    bdims_ = vol.blockDims();
    const size_t n = vol.blockCount();
    mu_.resize(n);
    w_.resize(n);
    has_measured_.assign(n, 0);
    for (size_t id = 0; id < n; ++id) {
      mu_[id] = vol.channel(static_cast<int32_t>(id), 0);
      w_[id] = vol.channel(static_cast<int32_t>(id), 1);
      for (int i = 0; i < kBlockVoxels; ++i)
        if (measured(mu_[id][i], w_[id][i])) {
          has_measured_[id] = 1;
          break;
        }
    }
    // Coarse occupancy: cells of kCoarse[l]^3 blocks flagged when any block inside holds a
    // measured voxel, so rays cross empty space many blocks at a time.
    for (int l = 0; l < 2; ++l) {
      const int c = kCoarse[l];
      cdims_[l] = (bdims_.array() + (c - 1)) / c;
      coarse_[l].assign(static_cast<size_t>(cdims_[l].prod()), 0);
    }
    for (size_t id = 0; id < n; ++id) {
      if (!has_measured_[id]) continue;
      const Eigen::Vector3i& bc = vol.blockCoord(static_cast<int32_t>(id));
      for (int l = 0; l < 2; ++l) coarse_[l][coarseIndex(l, bc / kCoarse[l])] = 1;
    }
  }

  static constexpr int kCoarse[2] = {16, 4};  ///< coarse cell sizes [blocks], coarsest first
  size_t coarseIndex(int l, const Eigen::Vector3i& cc) const {
    return static_cast<size_t>(cc.x() + int64_t(cdims_[l].x()) * (cc.y() + int64_t(cdims_[l].y()) * cc.z()));
  }
  /// Size [blocks] of the largest empty cell (coarse cell or block) around block bc, 0 when
  /// the block holds a measured voxel. bc must lie inside the block grid.
  int emptyCellBlocks(const Eigen::Vector3i& bc) const {
    for (int l = 0; l < 2; ++l)
      if (!coarse_[l][coarseIndex(l, bc / kCoarse[l])]) return kCoarse[l];
    return blockHasMeasured(vol_.blockId(bc)) ? 0 : 1;
  }
  bool insideBlocks(const Eigen::Vector3i& bc) const {
    return (bc.array() >= 0).all() && (bc.array() < bdims_.array()).all();
  }

  /// The comparison of the original sampler, in double: W > min_w and mu finite.
  bool measured(float mu, float W) const { return double(W) > min_w_d_ && std::isfinite(mu); }

  /// Block id of voxel ijk, or -1 outside the grid / unallocated.
  int32_t blockOf(int i, int j, int k) const {
    if (i < 0 || j < 0 || k < 0 || i >= dims_.x() || j >= dims_.y() || k >= dims_.z()) return -1;
    return vol_.blockIdLinear(i / kBlockSide +
                              int64_t(bdims_.x()) * (j / kBlockSide + int64_t(bdims_.y()) * (k / kBlockSide)));
  }
  bool blockHasMeasured(int32_t id) const { return id >= 0 && has_measured_[static_cast<size_t>(id)]; }

  /// mu of voxel ijk when measured.
  bool get(int i, int j, int k, double& mu) const {
    const int32_t id = blockOf(i, j, k);
    if (id < 0) return false;
    const int off = voxelOffset(i % kBlockSide, j % kBlockSide, k % kBlockSide);
    const float m = mu_[static_cast<size_t>(id)][off], W = w_[static_cast<size_t>(id)][off];
    if (!measured(m, W)) return false;
    mu = m;
    return true;
  }

  /// Trilinear mu (normalized) at grid coordinate g (voxel units, centres at integers + 0.5).
  bool sample(const Eigen::Vector3d& g, double& out) const {
    const Eigen::Vector3d q = g - Eigen::Vector3d::Constant(0.5);
    const Eigen::Vector3d f0 = q.array().floor();
    const Eigen::Vector3i i0 = f0.cast<int>();
    const Eigen::Vector3d f = q - f0;
    // All 8 neighbours inside one block (7 of 8 cases): one table look-up, 8 loads.
    if ((i0.array() >= 0).all() && ((i0.array() + 1) < dims_.array()).all() && (i0.x() % kBlockSide) < kBlockSide - 1 &&
        (i0.y() % kBlockSide) < kBlockSide - 1 && (i0.z() % kBlockSide) < kBlockSide - 1) {
      const int32_t id = blockOf(i0.x(), i0.y(), i0.z());
      if (id < 0) return false;
      const float* mu = mu_[static_cast<size_t>(id)];
      const float* w = w_[static_cast<size_t>(id)];
      const int base = voxelOffset(i0.x() % kBlockSide, i0.y() % kBlockSide, i0.z() % kBlockSide);
      double acc = 0;
      for (int c = 0; c < 8; ++c) {
        const int ox = c & 1, oy = (c >> 1) & 1, oz = (c >> 2) & 1;
        const int off = base + voxelOffset(ox, oy, oz);
        if (!measured(mu[off], w[off])) return false;
        acc += (ox ? f.x() : 1 - f.x()) * (oy ? f.y() : 1 - f.y()) * (oz ? f.z() : 1 - f.z()) * double(mu[off]);
      }
      out = acc;
      return true;
    }
    // The containing voxel first: most failing samples stop after one read.
    {
      const Eigen::Vector3d fg = g.array().floor();
      double m;
      if (!get(static_cast<int>(fg.x()), static_cast<int>(fg.y()), static_cast<int>(fg.z()), m)) return false;
    }
    double acc = 0;
    for (int c = 0; c < 8; ++c) {
      const int ox = c & 1, oy = (c >> 1) & 1, oz = (c >> 2) & 1;
      double m;
      if (!get(i0.x() + ox, i0.y() + oy, i0.z() + oz, m)) return false;
      acc += (ox ? f.x() : 1 - f.x()) * (oy ? f.y() : 1 - f.y()) * (oz ? f.z() : 1 - f.z()) * m;
    }
    out = acc;
    return true;
  }

 private:
  const TsdfVolume& vol_;
  double min_w_d_;
  Eigen::Vector3i dims_, bdims_;
  std::vector<const float*> mu_, w_;
  std::vector<uint8_t> has_measured_;
  Eigen::Vector3i cdims_[2];
  std::vector<uint8_t> coarse_[2];
};

}  // namespace

RaycastResult raycast(const TsdfVolume& vol, const Intrinsics& k, const Transform& T_W_C, const RaycastParams& p) {
  for (const auto& [img, name] : {std::pair{p.near_image, "near_image"}, std::pair{p.far_image, "far_image"}})
    if (img && (img->width() != k.width || img->height() != k.height))
      throwUsageError(std::string("RaycastParams::") + name,
                      "is " + std::to_string(img->width()) + "x" + std::to_string(img->height()) + ", the cast " +
                          std::to_string(k.width) + "x" + std::to_string(k.height));
  RaycastResult r;
  r.depth = DepthImage(k.width, k.height, 0.f);
  r.normals = NormalImage(k.width, k.height, Eigen::Vector3f::Zero());
  const Eigen::Matrix3d R = T_W_C.linear();
  const Eigen::Vector3d o_W = T_W_C.translation();
  const double vs = vol.voxelSize();
  const Eigen::Vector3d org = vol.origin();
  const Eigen::AlignedBox3d box = vol.box();
  const double blen = vs * kBlockSide;
  const VoxelReader reader(vol, p.min_weight);
  const bool skip_free = p.skip_free_space;
  const double trunc = vol.truncation();
  std::vector<size_t> hits(static_cast<size_t>(k.height), 0);
  parallelForChunks(static_cast<size_t>(k.height), 4, [&](size_t v0, size_t v1) {
    for (int v = static_cast<int>(v0); v < static_cast<int>(v1); ++v)
      for (int u = 0; u < k.width; ++u) {
        // Ray o + s d with d.z = 1 in the camera frame, so s is the depth z.
        const Eigen::Vector3d d_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        const Eigen::Vector3d d = R * d_C;
        double s0 = p.min_depth_m, s1 = p.max_depth_m;
        if (p.far_image) {
          const float far = (*p.far_image)(u, v);
          if (!(far > 0)) continue;
          s1 = std::min(s1, static_cast<double>(far));
        }
        if (p.near_image) s0 = std::max(s0, static_cast<double>((*p.near_image)(u, v)));
        for (int a = 0; a < 3; ++a) {  // slab clip against the volume box
          if (std::abs(d[a]) < 1e-12) {
            if (o_W[a] < box.min()[a] || o_W[a] > box.max()[a]) s1 = -1;
            continue;
          }
          double ta = (box.min()[a] - o_W[a]) / d[a], tb = (box.max()[a] - o_W[a]) / d[a];
          if (ta > tb) std::swap(ta, tb);
          s0 = std::max(s0, ta);
          s1 = std::min(s1, tb);
        }
        if (!(s1 > s0)) continue;
        const double len = d.norm();
        const double step = p.step_voxels * vs / len;
        const double s_start = s0 + 1e-9;
        double prev_s = 0, prev_mu = 0;
        bool have_prev = false;
        Eigen::Vector3i last_bc(std::numeric_limits<int>::min(), 0, 0);
        int last_empty = 1;
        for (long kk = 0;; ++kk) {
          const double s = s_start + static_cast<double>(kk) * step;
          if (!(s < s1)) break;
          const Eigen::Vector3d x = o_W + s * d;
          const Eigen::Vector3d g = (x - org) / vs;
          const Eigen::Vector3d fg = g.array().floor();
          const Eigen::Vector3i gi = fg.cast<int>();
          const Eigen::Vector3i bc((gi.array() >= 0).select(gi.array() / kBlockSide, -1));
          // Consecutive samples mostly share a block: look its emptiness up once.
          if (bc != last_bc) {
            last_bc = bc;
            last_empty = reader.insideBlocks(bc) ? reader.emptyCellBlocks(bc) : 1;
          }
          const int empty = last_empty;
          if (empty > 0) {
            // No sample in this empty cell (or outside the grid) can be valid: jump to the
            // first lattice sample past the cell's exit face (at least one step).
            have_prev = false;
            double exit = s1;
            for (int a = 0; a < 3; ++a) {
              if (std::abs(d[a]) < 1e-12) continue;
              const int cell = bc[a] >= 0 ? bc[a] / empty : -1;
              const double face = org[a] + (d[a] > 0 ? cell + 1 : cell) * (empty * blen);
              exit = std::min(exit, (face - o_W[a]) / d[a]);
            }
            const double jump = std::ceil((exit - s_start) / step);
            if (jump > static_cast<double>(kk + 1)) kk = static_cast<long>(jump) - 1;  // ++kk follows
            continue;
          }
          double mu;
          if (reader.sample(g, mu)) {
            if (have_prev && prev_mu > 0 && mu < 0) {
              const double sz = prev_s + (s - prev_s) * prev_mu / (prev_mu - mu);
              const Eigen::Vector3d xz = o_W + sz * d;
              const Eigen::Vector3d gz = (xz - org) / vs;
              Eigen::Vector3d grad = Eigen::Vector3d::Zero();
              for (int a = 0; a < 3; ++a) {
                Eigen::Vector3d e = Eigen::Vector3d::Zero();
                e[a] = 0.5;
                double mp, mm;
                if (reader.sample(gz + e, mp) && reader.sample(gz - e, mm)) grad[a] = mp - mm;
              }
              r.depth(u, v) = static_cast<float>(sz);
              if (grad.norm() > 0) r.normals(u, v) = (R.transpose() * grad.normalized()).cast<float>();
              ++hits[static_cast<size_t>(v)];
              break;
            }
            have_prev = true;
            prev_s = s;
            prev_mu = mu;
            if (skip_free && mu > 0) {
              const long extra = static_cast<long>((mu * trunc - vs) / len / step) - 1;
              if (extra > 0) kk += extra;
            }
          } else {
            have_prev = false;
          }
        }
      }
  });
  for (size_t h : hits) r.hits += h;
  return r;
}

}  // namespace probgrasp::fusion
