#pragma once
// The Panda of configs/robots/panda.yaml with its base 0.45 m behind the scene origin:
// the reachability set-up the planner tests share.
#include <string>

#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/robot/kinematics.hpp"

namespace probgrasp::grasp_test {

inline const robot::RobotModel& pandaModel() {
  static const robot::RobotModel m = robot::loadRobot("panda", std::string(PROBGRASP_SOURCE_DIR) + "/configs");
  return m;
}

inline grasp::Reachability pandaReach(double ik_time_budget_s) {
  grasp::Reachability reach;
  reach.robot = &pandaModel();
  reach.T_W_base.translation() = Eigen::Vector3d(-0.45, 0, 0);
  reach.ik.time_budget_s = ik_time_budget_s;
  return reach;
}

}  // namespace probgrasp::grasp_test
