#pragma once
// The eq 18 reading of a voxel for the pose resolution (thesis 5.3, note 17), written once
// over lanes (core/simd_lanes.hpp): VoxelReader reads one voxel with the Scalar lane, the
// PoseValueGrid copies rows with the SSE2 lane, and both run the same operations, so they
// give the same floats.
#include <cmath>
#include <cstdint>

#include <Eigen/Geometry>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/simd_lanes.hpp"
#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/grasp/pose_resolution.hpp"

namespace probgrasp::grasp::detail {

/// The PoseParams low-weight gate as the readers use it (min_weight <= 0: the literal rule).
struct Gate {
  float min_weight = 0;
  PoseParams::LowWeightRule rule = PoseParams::LowWeightRule::Free;
  double max_occupied = 0.5;
  explicit Gate(const PoseParams& p)
      : min_weight(p.min_weight > 0 ? static_cast<float>(p.min_weight) : 0.0f),
        rule(p.low_weight),
        max_occupied(p.max_occupied_probability) {
    if (!(max_occupied > 0.0 && max_occupied < 1.0)) throwUsageError("max_occupied_probability", "must lie in (0, 1)");
  }
  /// P(occupied) = P(d < 0) for d ~ N(mu, 1/W) = Phi(-mu sqrt(W)) = erfc(mu sqrt(W / 2)) / 2.
  bool probablyFree(float mu, float W) const { return 0.5 * std::erfc(mu * std::sqrt(0.5 * W)) < max_occupied; }
};

/// The Probability rule's mask, lane by lane (there is no lane erfc; low-weight voxels are
/// few). Out of line: the common path of eq18 stays free of the call's register spills.
template <class L>
__attribute__((noinline, cold)) typename L::F probablyFreeMask(typename L::F mu, typename L::F W, const Gate& g) {
  float m[L::W], w[L::W];
  std::uint32_t bits[L::W];
  L::store(m, mu);
  L::store(w, W);
  for (int k = 0; k < L::W; ++k) bits[k] = g.probablyFree(m[k], w[k]) ? ~std::uint32_t{0} : std::uint32_t{0};
  return L::loadMask(bits);
}

/// Mask of the lanes whose low-weight voxel reads +1 under the gate's rule.
template <class L>
typename L::F readsFree(typename L::F mu, typename L::F W, const Gate& g) {
  switch (g.rule) {
    case PoseParams::LowWeightRule::Free:
      return L::cmpeq(W, W);  // every lane (W is a number where this is asked)
    case PoseParams::LowWeightRule::MeanSign:
      return L::cmpgt(mu, L::set1(0.0f));
    case PoseParams::LowWeightRule::Probability:
      break;
  }
  return probablyFreeMask<L>(mu, W, g);
}

/// Eq 18 value of voxels (mu, W at W_ptr): known-free (mu NaN) -> +1, never observed
/// (W = 0) -> 0 (occupied), measured below the reliability gate -> by the LowWeightRule,
/// else mu. W is not loaded when every lane is known-free (most of the space around an
/// object; the weight channel is another cache line).
template <class L>
typename L::F eq18(typename L::F mu, const float* W_ptr, const Gate& g) {
  using F = typename L::F;
  const F one = L::set1(1.0f);
  const F known_free = L::isnan(mu);
  if (L::maskBits(known_free) == (1 << L::W) - 1) return one;
  const F W = L::load(W_ptr);
  const F measured = L::cmpgt(W, L::set1(0.0f));  // false for W = 0 and for NaN
  F v = L::and_(measured, mu);
  const F low = L::and_(measured, L::cmplt(W, L::set1(g.min_weight)));
  if (L::any(low)) v = simd::select<L>(L::and_(low, readsFree<L>(mu, W, g)), one, v);
  return simd::select<L>(known_free, one, v);
}

/// Eq 18 look-up of one voxel at grid coordinates g (voxel units): outside the grid ->
/// `outside` (0, occupied, unless the caller says the outside is free), an unallocated
/// block -> 0 (unknown), else eq18. Written against the block table directly: without a
/// PoseValueGrid this is the planner's innermost loop.
class VoxelReader {
 public:
  VoxelReader(const fusion::TsdfVolume& vol, const PoseParams& p)
      : vol_(vol), dims_(vol.voxelDims()), outside_(p.outside_is_occupied ? 0.0f : 1.0f), gate_(p) {}

  float value(const Eigen::Vector3d& g) const {
    const int i = static_cast<int>(std::floor(g.x())), j = static_cast<int>(std::floor(g.y())),
              k = static_cast<int>(std::floor(g.z()));
    if (i < 0 || j < 0 || k < 0 || i >= dims_.x() || j >= dims_.y() || k >= dims_.z()) return outside_;
    constexpr int B = fusion::kBlockSide;
    const int bx = i / B, by = j / B, bz = k / B;
    const int32_t id = vol_.blockId(Eigen::Vector3i(bx, by, bz));
    if (id < 0) return 0.0f;
    const int off = fusion::voxelOffset(i - bx * B, j - by * B, k - bz * B);
    return eq18<simd::Scalar>(vol_.channel(id, 0)[off], vol_.channel(id, 1) + off, gate_);
  }

 private:
  const fusion::TsdfVolume& vol_;
  Eigen::Vector3i dims_;
  float outside_;
  Gate gate_;
};

/// A pose in grid coordinates: a sample p maps to A p + b (A = R / h, b = (t - origin) / h),
/// the same products for every reader.
struct GridPose {
  Eigen::Matrix3d A;
  Eigen::Vector3d b;
  GridPose(const fusion::TsdfVolume& vol, const Eigen::Isometry3d& T_W_tcp) {
    const double inv_h = 1.0 / vol.voxelSize();
    A = T_W_tcp.linear() * inv_h;
    b = (T_W_tcp.translation() - vol.origin()) * inv_h;
  }
  Eigen::Vector3d operator()(const Eigen::Vector3d& p) const { return A * p + b; }
};

}  // namespace probgrasp::grasp::detail
