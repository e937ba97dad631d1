#pragma once
// Private to planner.cpp: the environment's known occupied voxels (measured at or above the
// eq 108 gate, mu <= 0), and two checks against them beyond the thesis (issue 14):
//  - the arm at an IK solution: the robot model's self-collision capsules of links
//    2 .. n-1 (link 0 and 1 stand on the table; link n and the hand are the gripper model's
//    boxes, checked by eq 108 with their exact geometry) must stay above the support plane
//    and clear of the voxels;
//  - the lift: boxes translated along a direction over a length must contain no voxel
//    centre outside an ignored box (the target object, which moves with the hand).
// Unknown space does not block either: the cameras see little of where the arm goes.
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/grasp/support_plane.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::grasp::detail {

/// An oriented box in world: centre and axes T_W_box, half edge lengths.
struct WorldBox {
  Eigen::Isometry3d T_W_box = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

/// True when the box moved by t * d for some t in [0, length] contains x (a slab test in
/// the box frame; d of unit length).
bool sweptBoxContains(const WorldBox& box, const Eigen::Vector3d& d, double length, const Eigen::Vector3d& x);

class ArmEnvironment {
 public:
  /// Collects the occupied voxel centres (world) per block, once per planning call; only
  /// the blocks meeting `region` when given.
  ArmEnvironment(const fusion::TsdfVolume& vol, double min_weight, const Eigen::AlignedBox3d* region = nullptr);
  /// True when every checked capsule at q clears the plane (null: none) by `clearance_m`
  /// and the voxels.
  bool clear(const robot::RobotModel& m, const Eigen::Isometry3d& T_W_base, const Eigen::VectorXd& q,
             const SupportPlane* plane, double clearance_m) const;
  /// True when no voxel centre outside `ignore` lies in a box swept along d over length.
  bool sweepClear(const std::vector<WorldBox>& boxes, const Eigen::Vector3d& d, double length,
                  const Eigen::AlignedBox3d& ignore) const;
  size_t occupiedVoxels() const { return occupied_; }

 private:
  struct Block {
    Eigen::Vector3d centre;
    double radius = 0;
    std::vector<Eigen::Vector3d> points;
  };
  std::vector<Block> blocks_;
  size_t occupied_ = 0;
};

}  // namespace probgrasp::grasp::detail
