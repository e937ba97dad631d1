// The approach sweep read brick by brick (approach_sweep.hpp).
#include "approach_sweep.hpp"

#include <cmath>

namespace probgrasp::grasp::detail {

BrickedSweep::BrickedSweep(const GripperSamples& s) : all_(s.points_tcp) {
  bricks_.reserve(s.bricks.size());
  for (const GripperSamples::Brick& b : s.bricks) {
    Brick out{b.centre, b.half, {}};
    out.points.reserve(b.end - b.begin);
    for (std::uint32_t k = b.begin; k < b.end; ++k) out.points.push_back(s.points_tcp[s.brick_points[k]]);
    bricks_.push_back(std::move(out));
  }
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
  for (const Brick& br : bricks_) {
    const Eigen::Vector3d c = A * br.centre + b;
    const Eigen::Vector3d e = (absA * br.half).array() + kMargin;
    const Eigen::Vector3i lo = (c - e).array().floor().cast<int>(), hi = (c + e).array().floor().cast<int>();
    if (grid.allOne(lo, hi)) continue;
    if (!(minValueOf(grid, br.points, T_W_tcp, unknown_free) > 0.0)) return false;
  }
  return true;
}

bool BrickedSweep::free(const fusion::TsdfVolume& vol, const PoseParams& p, const Eigen::Isometry3d& T_W_tcp,
                        bool unknown_free) const {
  return minValueOf(vol, p, all_, T_W_tcp, unknown_free) > 0.0;
}

}  // namespace probgrasp::grasp::detail
