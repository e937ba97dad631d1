#pragma once
// The safety check between a collision map file and the robot it is used for.
#include <string>

#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::robot {

/// Refuses (DataError naming `path` and its header's "robot") a map built for another robot
/// than `m`, or one whose header names none: its cells would be another arm's invalid
/// configurations, and a controller steering by them is unsafe.
void requireCollisionMapRobot(const CollisionMap& map, const RobotModel& m, const std::string& path);

}  // namespace probgrasp::robot
