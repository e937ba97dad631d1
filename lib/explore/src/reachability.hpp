#pragma once
// Eq 70's C_reach: a candidate is reachable when IK finds a flange pose that puts the
// eye-in-hand camera at the candidate and the joint vector is valid (limits, manipulability,
// self-collision, table).
#include <string>

#include <Eigen/Core>

#include "probgrasp/explore/next_best_view.hpp"

namespace probgrasp::explore::detail {

struct Reach {
  bool reachable = false;
  Eigen::VectorXd q;
  std::string note;
};

Reach checkReachability(const RobotState& robot, const Transform& T_W_C, int candidate_index);

}  // namespace probgrasp::explore::detail
