#pragma once
#include <string>

#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::robot::test {
inline std::string configDir() { return std::string(PROBGRASP_SOURCE_DIR) + "/configs"; }
inline const RobotModel& panda() {
  static const RobotModel m = loadRobot("panda", configDir());
  return m;
}
inline Eigen::VectorXd readyQ() { return panda().ready; }
/// A small Panda region around the base-collision zone, coarse enough for brute force.
inline CollisionMapParams smallRegionParams(double step_deg) {
  CollisionMapParams p;
  p.step_rad = step_deg * M_PI / 180.0;
  p.region_lower_rad = {-0.6, -1.77, -0.5, -3.08, -0.5, -0.02};
  p.region_upper_rad = {0.6, 0.2, 0.5, -1.5, 0.5, 3.76};
  p.leaf_size = 8;
  return p;
}
}  // namespace probgrasp::robot::test
