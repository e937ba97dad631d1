#pragma once
// The path from the loop's stop configuration to the pre-grasp (thesis 5.4): the straight
// joint-space line when it is free, otherwise OMPL's RRT-Connect in joint space under a
// time budget (2 s) and a deterministic iteration budget, with OMPL's sampler seeded from
// the trial seed. A configuration is valid when it keeps the joint-limit margin, is free of
// self-collision (the model's capsule pairs) and every capsule on link 2 and beyond (the
// arm and the hand) clears the table and the scene's objects (simulator ground truth, FCL)
// by `clearance_m`. No path within the budget: the trial's outcome is "no-path".
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "probgrasp/core/transform.hpp"
#include "probgrasp/core/triangle_mesh.hpp"
#include "probgrasp/grasp/gripper.hpp"
#include "probgrasp/robot/robot_model.hpp"
#include "probgrasp/sim/scene.hpp"

namespace probgrasp::sim {

/// Configs/sim `arm` keys path_*; units in the names.
struct PathParams {
  double time_budget_s = 2.0;  ///< thesis 5.4: 2 s (wall clock; a guard, see max_iterations)
  /// RRT-Connect iterations at most: the budget that keeps a seeded run deterministic
  /// (the wall-clock budget only ends runs that a slow machine would not finish).
  int max_iterations = 20000;
  double check_step_rad = 0.01;    ///< joint-space distance between checked states on a motion
  double clearance_m = 0.01;       ///< capsules keep this distance to the table and objects
  double limit_margin_rad = 0.02;  ///< joint-limit margin of a valid configuration
  double range_rad = 0.0;          ///< RRT-Connect's extension length (0: OMPL's default)
  int goal_ik_attempts = 16;       ///< IK seeds tried for a valid pre-grasp configuration
  double goal_ik_budget_s = 0.02;  ///< per IK attempt (thread CPU time)
  void validate(const std::string& source) const;
};

/// An obstacle mesh in world.
struct MeshObstacle {
  std::shared_ptr<const TriangleMesh> mesh;
  Transform T_W_O = Transform::Identity();
};

/// The validity of arm configurations against a static scene (FCL capsules vs meshes and
/// the table box; self-collision and joint limits from lib/robot).
class ArmSceneChecker {
 public:
  ArmSceneChecker(const robot::RobotModel& m, const std::vector<MeshObstacle>& obstacles, const Transform& T_W_table,
                  const Eigen::Vector3d& table_size_m, double clearance_m, double limit_margin_rad);
  ~ArmSceneChecker();
  ArmSceneChecker(const ArmSceneChecker&) = delete;
  ArmSceneChecker& operator=(const ArmSceneChecker&) = delete;
  bool valid(const Eigen::VectorXd& q) const;
  long checks() const { return checks_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  mutable long checks_ = 0;
};

/// The checker of a simulated scene: its objects and table.
std::unique_ptr<ArmSceneChecker> sceneChecker(const robot::RobotModel& m, const SimScene& scene, const PathParams& p);

using ValidityFn = std::function<bool(const Eigen::VectorXd&)>;

/// True when every state on the straight line a -> b, at most `step_rad` apart (max norm),
/// is valid (both ends included).
bool motionValid(const ValidityFn& valid, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double step_rad);

struct JointPath {
  bool found = false;
  std::string method;                      ///< "straight" | "rrt_connect" | "" (none)
  std::string failure;                     ///< "" | "start_invalid" | "goal_ik" | "goal_invalid" | "budget"
  std::vector<Eigen::VectorXd> waypoints;  ///< start ... goal (every motion between checked)
  double length_rad = 0;                   ///< sum of the Euclidean joint-space segment lengths
  int iterations = 0;                      ///< RRT-Connect iterations used
  long validity_checks = 0;
};
nlohmann::json toJson(const JointPath& p);

/// The straight line when free, else RRT-Connect (seeded by `seed`) within p's budgets.
JointPath planJointPath(const robot::RobotModel& m, const ValidityFn& valid, const Eigen::VectorXd& start,
                        const Eigen::VectorXd& goal, const PathParams& p, std::uint64_t seed);

/// The pre-grasp of the execution (T_W_tcp moved back by `pre_grasp_distance_m` along the
/// approach axis +z_tcp, execution.cpp) as a flange pose, its IK solution valid under
/// `checker` (seeded by the stop configuration, then by `goal_ik_attempts` random
/// restarts), and the path from `q_stop` to it. failure "goal_ik" when no valid solution.
JointPath planPreGraspPath(const robot::RobotModel& m, const ArmSceneChecker& checker,
                           const grasp::GripperModel& gripper, const Transform& T_W_tcp, double pre_grasp_distance_m,
                           const Eigen::VectorXd& q_stop, const PathParams& p, std::uint64_t seed);

}  // namespace probgrasp::sim
