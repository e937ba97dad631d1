#pragma once
// Validity of a configuration (thesis 4.5.1's three conditions plus the table plane), in
// two forms:
//  - solutionInvalidityReasons: the exact check of a FULL joint vector, as an IK solution
//    is executed (every joint's limit with the margin, self-collision with the hand/link7
//    at the real wrist angle, manipulability, the table plane). Callers that validate a
//    solution (grasp planner, view planner, controller goals) use this one.
//  - configurationInvalid / invalidityReasons (collision_map.hpp): the collision map's
//    6-D definition, joint 7 held at CollisionMapParams::fixed_last_joint_rad.
// Both use nearJointLimit, the one joint-limit rule.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/robot_model.hpp"
#include "probgrasp/robot/self_collision.hpp"

namespace probgrasp::robot {

/// True when v is closer than margin_rad to a limit of joint j (or outside its range).
inline bool nearJointLimit(const Joint& j, double v, double margin_rad) {
  return v - j.lower_rad < margin_rad || j.upper_rad - v < margin_rad;
}

/// True when q is within margin_rad of a joint limit on any of the first `joints` joints
/// (all m.dof() if -1). The one joint-limit rule. UsageError when q is shorter than that.
bool nearJointLimit(const RobotModel& m, const Eigen::VectorXd& q, double margin_rad, int joints = -1);

/// The table plane of p as an obstacle for the capsules on link 2 and beyond (none when
/// p.table_height_m is NaN).
std::vector<PlaneObstacle> tableObstacles(const CollisionMapParams& p);

/// Every reason (InvalidReason bits) a full configuration (all m.dof() joints, q7 as
/// given, not the ready value) is invalid: joint limits with p.limit_margin_rad on ALL
/// joints, self-collision at q, manipulability at p.frame below p.min_manipulability, the
/// table plane p.table_height_m (when finite). 0 = valid. UsageError when q has the wrong
/// size or a non-finite entry.
unsigned solutionInvalidityReasons(const RobotModel& m, const CollisionMapParams& p, const Eigen::VectorXd& q);
/// "valid", or the reasons joined by '+' in bit order: "limit", "manipulability",
/// "self_collision", "table" (e.g. "limit+self_collision").
std::string invalidityReasonName(unsigned reasons);

inline bool solutionInvalid(const RobotModel& m, const CollisionMapParams& p, const Eigen::VectorXd& q) {
  return solutionInvalidityReasons(m, p, q) != 0;
}

}  // namespace probgrasp::robot
