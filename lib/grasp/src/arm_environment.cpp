// The arm's capsules against the support plane and the fused occupied voxels
// (arm_environment.hpp).
#include "arm_environment.hpp"

#include <cmath>

#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"

namespace probgrasp::grasp::detail {

ArmEnvironment::ArmEnvironment(const fusion::TsdfVolume& vol, double min_weight) {
  constexpr int B = fusion::kBlockSide;
  const double h = vol.voxelSize();
  const float gate = static_cast<float>(std::max(min_weight, 0.0));
  for (const int32_t id : vol.sortedBlockIds()) {
    const float* mu = vol.channel(id, 0);
    const float* W = vol.channel(id, 1);
    const Eigen::Vector3i v0 = vol.blockCoord(id) * B;
    Block b;
    for (int z = 0; z < B; ++z)
      for (int y = 0; y < B; ++y)
        for (int x = 0; x < B; ++x) {
          const int off = fusion::voxelOffset(x, y, z);
          if (!(W[off] > 0.0f) || W[off] < gate || !(mu[off] <= 0.0f)) continue;  // NaN mu: known free
          b.points.push_back(vol.voxelCenter(v0 + Eigen::Vector3i(x, y, z)));
        }
    if (b.points.empty()) continue;
    b.centre = vol.voxelCenter(v0) + Eigen::Vector3d::Constant(0.5 * (B - 1) * h);
    b.radius = 0.5 * std::sqrt(3.0) * B * h;
    occupied_ += b.points.size();
    blocks_.push_back(std::move(b));
  }
}

bool ArmEnvironment::clear(const robot::RobotModel& m, const Eigen::Isometry3d& T_W_base, const Eigen::VectorXd& q,
                           double plane_z_m) const {
  const robot::ChainPoses poses = robot::forwardKinematics(m, q);
  const robot::SelfCollisionChecker checker(m);
  for (int c = 0; c < static_cast<int>(m.capsules.size()); ++c) {
    const robot::Capsule& cap = m.capsules[static_cast<size_t>(c)];
    if (cap.frame < 2 || cap.frame >= m.dof()) continue;
    Eigen::Vector3d p0, p1;
    checker.capsuleInBase(poses, c, p0, p1);
    p0 = T_W_base * p0;
    p1 = T_W_base * p1;
    const double r = cap.radius_m;
    if (std::isfinite(plane_z_m) && std::min(p0.z(), p1.z()) - r < plane_z_m) return false;
    for (const Block& b : blocks_) {
      if (robot::segmentSegmentDistance(p0, p1, b.centre, b.centre) > r + b.radius) continue;
      for (const Eigen::Vector3d& x : b.points)
        if (robot::segmentSegmentDistance(p0, p1, x, x) < r) return false;
    }
  }
  return true;
}

}  // namespace probgrasp::grasp::detail
