#pragma once
// Test helper: heights (world z) of the gripper's boxes, computed from their corners
// independently of the planner's plane checks.
#include <algorithm>
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/grasp/gripper.hpp"

namespace probgrasp::grasp_test {

// Lowest world z of the boxes' corners under T (a box's lowest point is a corner).
inline double lowestCorner(const std::vector<grasp::GripperBox>& boxes, const Eigen::Isometry3d& T) {
  double lo = 1e9;
  for (const grasp::GripperBox& b : boxes)
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c((k & 1 ? 0.5 : -0.5) * b.size_m.x(), (k & 2 ? 0.5 : -0.5) * b.size_m.y(),
                              (k & 4 ? 0.5 : -0.5) * b.size_m.z());
      lo = std::min(lo, (T * (b.T_tcp_box * c)).z());
    }
  return lo;
}

}  // namespace probgrasp::grasp_test
