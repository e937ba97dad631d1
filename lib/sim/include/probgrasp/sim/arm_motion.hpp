#pragma once
// The arm of the closed loop (thesis 4.5, 5.4): the Panda's joints integrated at the control
// rate (1 kHz) under the repulsive null-space controller of lib/control (eq 81-83 attractive
// motion at the linear speed of Table 9 with look-at, eq 85-89 repulsion from the joint-space
// collision map), with the joint position, velocity and acceleration limits enforced; the
// camera pose is the arm's forward kinematics of its "camera" frame (world = robot base).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "probgrasp/control/controller.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/robot_model.hpp"
#include "probgrasp/sim/path_planner.hpp"

namespace probgrasp::sim {

/// The simulated arm of the loop (configs/sim `arm` section); units in the names. Used when
/// the trial has a robot (TrialInputs::arm_robot, `probgrasp sim --robot`).
struct ArmParams {
  double alpha = 0.1;               ///< repulsive weight (eq 89)
  double beta = 10.0;               ///< null-space weight (eq 89)
  double d_thr_rad = 0.3;           ///< activation threshold of eq 88 [rad]
  int knn_k = 500;                  ///< map neighbours per query (eq 87)
  double goal_tolerance_m = 0.005;  ///< a view counts as reached within this distance
  int start_rolls = 8;              ///< rolls about the optical axis tried for the start IK
  double start_ik_budget_s = 0.01;  ///< per roll (thread CPU time)
  /// When the arm cannot put the camera on the scene's start view (the Panda cannot hold a
  /// camera 0.45 m from the target on the robot's side at 50 deg: joint limits), the start
  /// moves on the look-at ray around the target: out by up to start_max_retreat_m in 5 cm
  /// steps and tilted by up to start_max_tilt_deg in 10 deg steps (nearest first).
  double start_max_retreat_m = 0.2;
  double start_max_tilt_deg = 20.0;
  double collision_map_step_deg = 7.5;  ///< the CLI's cached map (thesis 4.5.1)
  PathParams path;                      ///< path_* keys
  /// The controller at control period dt_s (eq 81-89; linear speed of Table 9).
  control::ControllerParams controller(double dt_s, double linear_speed_m_s) const;
  void validate(const std::string& source) const;
};

/// Joint position limits as a velocity bound: joint i may move towards a limit at most as
/// fast as it can still brake before it with its acceleration limit (v <= sqrt(2 a d)), and
/// not beyond it within one period (v <= d / dt); the command is clipped per joint.
Eigen::VectorXd limitToPositions(const Eigen::VectorXd& qdot, const Eigen::VectorXd& q, const Eigen::VectorXd& lower,
                                 const Eigen::VectorXd& upper, const Eigen::VectorXd& amax, double dt);

/// Counters of how often the limits bound the command (reported per trial).
struct ArmLimitStats {
  long steps = 0;
  long velocity_or_acceleration_bound = 0;  ///< steps where limitVelocity changed the command
  long position_bound = 0;                  ///< steps where limitToPositions clipped a joint
  long position_held = 0;                   ///< steps where a joint reached its limit and was held there
  double min_limit_distance_rad = 1e9;      ///< smallest distance of a joint to its limit
  double min_map_distance_rad = 1e9;        ///< smallest distance to the map's surface cells (with a map)
};

class ArmMotion {
 public:
  /// `map` may be null (no repulsion). `p.dt_s` is the control period.
  ArmMotion(const robot::RobotModel& m, const robot::CollisionMap* map, const control::ControllerParams& p,
            const Eigen::VectorXd& q0);
  /// One control period of `dt` [s] (<= p.dt_s) towards the camera position `goal`, looking
  /// at `target`, on the view sphere of `view_radius_m` around it (eq 81 proj_S, 82, 83, 89).
  void step(const Eigen::Vector3d& goal, const Eigen::Vector3d& target, double view_radius_m, double dt);
  Transform cameraPose() const { return T_W_C_; }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& startQ() const { return q0_; }
  const Eigen::VectorXd& qdot() const { return qd_; }
  const ArmLimitStats& stats() const { return stats_; }
  const robot::RobotModel& model() const { return m_; }
  bool hasMap() const { return has_map_; }

 private:
  const robot::RobotModel& m_;
  control::Controller controller_;
  bool has_map_;
  int cam_;
  Eigen::VectorXd q0_, q_, qd_, lower_, upper_, vmax_, amax_;
  Transform T_W_C_;
  ArmLimitStats stats_;
};

struct ArmStart {
  Eigen::VectorXd q;
  Transform T_W_C = Transform::Identity();  ///< the camera at q
  double retreat_m = 0, tilt_deg = 0;       ///< how far the start moved out / in polar angle
};
/// The start configuration for the requested camera pose looking at `centre` (ArmParams'
/// start search); nullopt when no candidate is reachable and valid.
std::optional<ArmStart> armStart(const robot::RobotModel& m, const Transform& T_W_C_requested,
                                 const Eigen::Vector3d& centre, const robot::CollisionMapParams& validity,
                                 const ArmParams& p, std::uint64_t seed);

/// Start and current configuration [rad] and the limit counters (the trial line's `arm`).
nlohmann::json toJson(const ArmMotion& a);

/// A valid configuration (robot::solutionInvalid with `validity`'s margins) whose camera
/// frame is at `T_W_C` up to a rotation about the optical axis (the image roll is free:
/// `rolls` values tried in turn, the lookAt roll first); nullopt when none is found.
std::optional<Eigen::VectorXd> cameraConfiguration(const robot::RobotModel& m, const Transform& T_W_C,
                                                   const robot::CollisionMapParams& validity, std::uint64_t seed,
                                                   int rolls = 8, double ik_budget_s = 0.01);

}  // namespace probgrasp::sim
