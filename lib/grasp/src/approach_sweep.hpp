#pragma once
// Private to planner.cpp: the approach sweep's eq 108 reading over a swept hand's samples,
// brick by brick (issue 14, speed): a brick of sample points whose box maps into grid
// tiles that cannot block is not read: with never observed space free (the default), tiles
// without an observed voxel reading <= 0 (PoseValueGrid::noneBlocking), else tiles that
// read exactly 1 (PoseValueGrid::allOne). The others are read by minValueOf
// (pose_resolution.hpp) with its rule for never-observed space. The decision "every read
// value > 0" is the one of minValueOf over all points: a skipped brick's points would each
// read > 0 or lie in never observed space.
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/grasp/pose_resolution.hpp"

namespace probgrasp::grasp::detail {

class BrickedSweep {
 public:
  /// `samples` with bricks (sampleGripper); their points are copied brick by brick.
  explicit BrickedSweep(const GripperSamples& samples);
  /// True when the samples under T_W_tcp read > 0 wherever minValueOf(.., unknown_free)
  /// reads them (the grid: bricks skipped where they cannot block unless `every_point`, the reference
  /// the tests compare with; the volume: every point).
  bool free(const PoseValueGrid& grid, const Eigen::Isometry3d& T_W_tcp, bool unknown_free,
            bool every_point = false) const;
  bool free(const fusion::TsdfVolume& vol, const PoseParams& p, const Eigen::Isometry3d& T_W_tcp,
            bool unknown_free) const;
  size_t points() const { return all_.size(); }

 private:
  struct Brick {
    Eigen::Vector3d centre, half;
    std::vector<Eigen::Vector3d> points;
    std::vector<Eigen::Vector3d> probe;  ///< one of the points (the middle one)
  };
  struct Group {
    Eigen::Vector3d centre, half;  ///< half = inf: no bounds (never skipped)
    std::uint32_t begin, end;      ///< range in bricks_
  };
  std::vector<Brick> bricks_;
  std::vector<Group> groups_;
  std::vector<Eigen::Vector3d> all_;
};

}  // namespace probgrasp::grasp::detail
