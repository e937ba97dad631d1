#pragma once
// Inverse kinematics comparable to Trac-IK: damped Newton / Levenberg-Marquardt steps
// within the joint limits (active set: a joint pushed against its limit leaves the
// Jacobian so the others compensate) with stall-detecting random restarts, interleaved
// with an SQP solve (NLopt SLSQP, bound-constrained) on every fourth attempt, under a time
// budget. Single-threaded and interleaved (not two threads) so results are reproducible
// for a given seed in "speed" mode as long as the budget is not hit.
#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::robot {

enum class IkMode {
  kSpeed,           ///< return the first valid solution
  kDistance,        ///< within the budget, the valid solution closest to the seed
  kManipulability,  ///< within the budget, the valid solution of largest manipulability
};
IkMode parseIkMode(const std::string& s);  ///< "speed" | "distance" | "manipulability"

struct IkParams {
  IkMode mode = IkMode::kSpeed;
  double time_budget_s = 0.005;  ///< default 5 ms
  /// Measure the budget in this thread's CPU time instead of wall-clock time. For
  /// benchmarking on a loaded machine (preemption then does not eat the budget); the
  /// controller-level default stays wall-clock.
  bool cpu_time_budget = false;
  double tol_position_m = 1e-5;
  double tol_rotation_rad = 1e-4;
  int frame_id = -1;        ///< -1: flange
  int max_iterations = 60;  ///< per local solve
  std::uint64_t seed = 1;   ///< random restarts
};

struct IkResult {
  bool ok = false;
  Eigen::VectorXd q;
  double position_error_m = 0, rotation_error_rad = 0;
  int attempts = 0;
  int sqp_attempts = 0;  ///< of which SLSQP solves
  std::string solver;    ///< "lma" | "slsqp"
  double elapsed_s = 0;
};

/// Pose error (target - current) as [dp; angle*axis] in the base frame.
Eigen::Matrix<double, 6, 1> poseError(const Eigen::Isometry3d& target, const Eigen::Isometry3d& current);

IkResult solveIk(const RobotModel& m, const Eigen::Isometry3d& target, const Eigen::VectorXd& q_seed,
                 const IkParams& p);

}  // namespace probgrasp::robot
