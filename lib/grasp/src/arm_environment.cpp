// The environment's occupied voxels against the arm's capsules and the lifted hand
// (arm_environment.hpp).
#include "arm_environment.hpp"

#include <algorithm>
#include <cmath>

#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"

namespace probgrasp::grasp::detail {

bool sweptBoxContains(const WorldBox& box, const Eigen::Vector3d& d, double length, const Eigen::Vector3d& x) {
  const Eigen::Matrix3d Rt = box.T_W_box.linear().transpose();
  const Eigen::Vector3d p = Rt * (x - box.T_W_box.translation()), e = Rt * d;
  // x - t e lies in [-half, half] on every axis for some t in [0, length].
  double t0 = 0.0, t1 = length;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(e[a]) < 1e-12) {
      if (std::abs(p[a]) > box.half[a]) return false;
      continue;
    }
    double lo = (p[a] - box.half[a]) / e[a], hi = (p[a] + box.half[a]) / e[a];
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo);
    t1 = std::min(t1, hi);
    if (t0 > t1) return false;
  }
  return true;
}

ArmEnvironment::ArmEnvironment(const fusion::TsdfVolume& vol, double min_weight, const Eigen::AlignedBox3d* region) {
  constexpr int B = fusion::kBlockSide;
  const double h = vol.voxelSize();
  const float gate = static_cast<float>(std::max(min_weight, 0.0));
  for (const int32_t id : vol.sortedBlockIds()) {
    const Eigen::Vector3i v0 = vol.blockCoord(id) * B;
    if (region) {
      const Eigen::Vector3d lo = vol.voxelCenter(v0), hi = vol.voxelCenter(v0 + Eigen::Vector3i::Constant(B - 1));
      if (!region->intersects(Eigen::AlignedBox3d(lo, hi))) continue;
    }
    const float* mu = vol.channel(id, 0);
    const float* W = vol.channel(id, 1);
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
                           const SupportPlane* plane, double clearance_m) const {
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
    // A capsule's lowest point lies on one of its end spheres.
    if (plane && std::min(plane->height(p0), plane->height(p1)) - r < clearance_m) return false;
    for (const Block& b : blocks_) {
      if (robot::segmentSegmentDistance(p0, p1, b.centre, b.centre) > r + b.radius) continue;
      for (const Eigen::Vector3d& x : b.points)
        if (robot::segmentSegmentDistance(p0, p1, x, x) < r) return false;
    }
  }
  return true;
}

bool ArmEnvironment::sweepClear(const std::vector<WorldBox>& boxes, const Eigen::Vector3d& d, double length,
                                const Eigen::AlignedBox3d& ignore) const {
  for (const WorldBox& box : boxes) {
    // The swept box lies within this sphere: culls whole blocks.
    const Eigen::Vector3d c = box.T_W_box.translation() + 0.5 * length * d;
    const double r = box.half.norm() + 0.5 * length;
    for (const Block& b : blocks_) {
      if ((b.centre - c).norm() > r + b.radius) continue;
      for (const Eigen::Vector3d& x : b.points)
        if (!ignore.contains(x) && sweptBoxContains(box, d, length, x)) return false;
    }
  }
  return true;
}

}  // namespace probgrasp::grasp::detail
