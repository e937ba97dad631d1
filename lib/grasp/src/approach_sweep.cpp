// The approach sweep read brick by brick (approach_sweep.hpp).
#include "approach_sweep.hpp"

#include <cmath>

namespace probgrasp::grasp::detail {

BrickedSweep::BrickedSweep(const GripperSamples& s) : all_(s.points_tcp) {
  bricks_.reserve(s.bricks.size());
  for (const GripperSamples::Brick& b : s.bricks) {
    Brick out{b.centre, b.half, {}, {}};
    out.points.reserve(b.end - b.begin);
    for (std::uint32_t k = b.begin; k < b.end; ++k) out.points.push_back(s.points_tcp[s.brick_points[k]]);
    out.probe.push_back(out.points[out.points.size() / 2]);
    bricks_.push_back(std::move(out));
  }
  for (const GripperSamples::BrickGroup& g : s.groups) groups_.push_back({g.centre, g.half, g.begin, g.end});
  if (groups_.empty() && !bricks_.empty())
    groups_.push_back(
        {Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(INFINITY), 0, static_cast<std::uint32_t>(bricks_.size())});
}

bool BrickedSweep::free(const PoseValueGrid& grid, const Eigen::Isometry3d& T_W_tcp, bool unknown_free,
                        bool every_point) const {
  if (bricks_.empty() || every_point) return minValueOf(grid, all_, T_W_tcp, unknown_free) > 0.0;
  // Grid coordinates of a TCP-frame point: A p + b (the readers' GridPose). A brick's points
  // lie within |A| half of its centre's image; the margin covers rounding (far below a
  // voxel), as in the pose resolution's brick skipping.
  const fusion::TsdfVolume& vol = grid.volume();
  const double inv_h = 1.0 / vol.voxelSize();
  const Eigen::Matrix3d A = T_W_tcp.linear() * inv_h;
  const Eigen::Vector3d b = (T_W_tcp.translation() - vol.origin()) * inv_h;
  const Eigen::Matrix3d absA = A.cwiseAbs();
  constexpr double kMargin = 1e-6;
  // A box whose points cannot block: with unknown_free, no observed voxel reading <= 0
  // under it (never observed space does not block the sweep); else every voxel reads 1.
  auto cannotBlock = [&](const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
    if (!half.allFinite()) return false;
    const Eigen::Vector3d c = A * centre + b;
    const Eigen::Vector3d e = (absA * half).array() + kMargin;
    const Eigen::Vector3i lo = (c - e).array().floor().cast<int>(), hi = (c + e).array().floor().cast<int>();
    return unknown_free ? grid.noneBlocking(lo, hi) : grid.allOne(lo, hi);
  };
  // A group of bricks that cannot block is not looked into. The other bricks are probed at
  // one point each first (any point that blocks decides), then read in full.
  thread_local std::vector<const Brick*> busy;
  busy.clear();
  for (const Group& gr : groups_) {
    if (cannotBlock(gr.centre, gr.half)) continue;
    for (std::uint32_t k = gr.begin; k < gr.end; ++k)
      if (!cannotBlock(bricks_[k].centre, bricks_[k].half)) busy.push_back(&bricks_[k]);
  }
  for (const Brick* br : busy)
    if (!(minValueOf(grid, br->probe, T_W_tcp, unknown_free) > 0.0)) return false;
  for (const Brick* br : busy)
    if (!(minValueOf(grid, br->points, T_W_tcp, unknown_free) > 0.0)) return false;
  return true;
}

bool BrickedSweep::free(const fusion::TsdfVolume& vol, const PoseParams& p, const Eigen::Isometry3d& T_W_tcp,
                        bool unknown_free) const {
  return minValueOf(vol, p, all_, T_W_tcp, unknown_free) > 0.0;
}

}  // namespace probgrasp::grasp::detail
