#pragma once
// The Panda model of configs/robots/panda.yaml for the arm and path tests.
#include <string>

#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::sim::test {

inline const robot::RobotModel& panda() {
  static const robot::RobotModel m = robot::loadRobot("panda", std::string(PROBGRASP_SOURCE_DIR) + "/configs");
  return m;
}

}  // namespace probgrasp::sim::test
