#pragma once
// Private to planner.cpp: the arm at an IK solution against the environment (issue 14,
// beyond the thesis): the robot model's self-collision capsules of links 2 .. n-1 (link 0
// and 1 stand on the table; link n and the hand are the gripper model's hand and wrist
// boxes, checked by eq 108 with their exact geometry) must stay above the support plane
// and clear of the fused volume's occupied voxels (measured at or above the eq 108 gate,
// mu <= 0). Unknown space does not block the arm: the cameras see little of where it goes.
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::grasp::detail {

class ArmEnvironment {
 public:
  /// Collects the occupied voxel centres (world) per block, once per planning call.
  ArmEnvironment(const fusion::TsdfVolume& vol, double min_weight);
  /// True when every checked capsule at q clears the plane (NaN: none) and the voxels.
  bool clear(const robot::RobotModel& m, const Eigen::Isometry3d& T_W_base, const Eigen::VectorXd& q,
             double plane_z_m) const;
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
