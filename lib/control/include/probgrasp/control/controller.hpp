#pragma once
// The null-space repulsive controller of thesis 4.5 (eq 81-90, THESIS-NOTES notes 12-14)
// and the potential-field baseline (eq 90), plus a kinematic simulator that enforces the
// joint velocity and acceleration limits at the control rate.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/robot/knn_cache.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::control {

enum class Law { kProposed /* eq 89 */, kPotentialField /* eq 90 */ };
std::string lawName(Law l);

struct ControllerParams {
  Law law = Law::kProposed;
  double linear_speed_m_s = 0.05;  ///< l_vd of eq 81
  double alpha = 0.1;              ///< repulsive weight (eq 89/90)
  double beta = 10.0;              ///< null-space weight (eq 89)
  double d_thr_rad = 0.3;          ///< activation threshold of eq 88 [rad] (not printed in the thesis)
  size_t k = 500;                  ///< neighbours per query (note 19)
  /// Neighbours kept between steps by robot::KnnCache (exact; 0: query the tree every step).
  size_t knn_cache = 2000;
  double dt_s = 0.001;                                    ///< control period (1 kHz)
  double slow_radius_m = 0.02;                            ///< linear speed ramps down within this distance of the goal
  double damping = 1e-4;                                  ///< damped pseudo-inverse lambda^2 (numerical guard)
  int camera_frame = -1;                                  ///< frame id of the camera (-1: "camera")
  Eigen::Vector3d scan_target = Eigen::Vector3d::Zero();  ///< point kept at the image centre
  Eigen::Vector3d goal_position = Eigen::Vector3d::Zero();  ///< camera position goal (base frame)
  double view_radius_m = 0.0;  ///< view-sphere radius around the scan target (0: no projection)
};

/// Eq 88 with x = (d_thr - d)/d_thr (note 14): 1 far away, 0 at the collision, guarded.
double activation(double d, double d_thr);

/// Eq 85-87 with the sign of note 13: mean of (q - q_c)/||q - q_c||^3 over the neighbours
/// (6-D map configurations; the result has the model's dof, later joints 0).
Eigen::VectorXd repulsiveDirection(const Eigen::VectorXd& q, const std::vector<Eigen::VectorXd>& neighbours);

/// Eq 81 with proj_S: the linear velocity, projected onto the view sphere's tangent plane
/// when it would carry the camera inside the sphere.
Eigen::Vector3d attractiveLinear(const Eigen::Vector3d& camera, const ControllerParams& p);
/// Eq 82: angular velocity (camera frame) turning the optical axis (0,0,1) to the target.
Eigen::Vector3d lookAtAngular(const Eigen::Isometry3d& T_B_C, const Eigen::Vector3d& target);

/// Reduced Jacobian (eq 83): linear rows and the camera-frame omega_x, omega_y rows.
Eigen::MatrixXd reducedJacobian(const Eigen::MatrixXd& J, const Eigen::Matrix3d& R_B_C);
/// Null-space projector of eq 89 restricted to the first `mapped` joints (the ones the
/// collision map covers; later joints are frozen, their rows and columns are 0): the
/// null space of J's first `mapped` columns, embedded. With mapped = dof it is N = I - J# J.
/// Why: the map fixes joint 7, so its gradient says nothing about joint 7's limits, yet
/// the full N mixes the gradient into joint 7 (the dropped optical-axis rotation is mostly
/// joint 7) and beta = 10 drove it into its limit in fig41.
Eigen::MatrixXd mappedNullSpace(const Eigen::MatrixXd& J, int mapped, double lambda);
/// Damped pseudo-inverse J^T (J J^T + lambda I)^-1.
Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& J, double lambda);

struct StepInfo {
  Eigen::VectorXd qdot;    ///< commanded (before limits)
  double nearest_rad = 0;  ///< distance to the nearest invalid configuration
  double activation = 1;
};

class Controller {
 public:
  Controller(const robot::RobotModel& model, const robot::CollisionMap* map, ControllerParams p);
  /// One control cycle at q: eq 89 or eq 90.
  StepInfo step(const Eigen::VectorXd& q);
  const ControllerParams& params() const { return p_; }
  /// Moves the goal between cycles (the loop's policy re-plans the next view): the camera
  /// position goal, the point kept at the image centre and the view-sphere radius.
  void setTargets(const Eigen::Vector3d& goal_position, const Eigen::Vector3d& scan_target, double view_radius_m) {
    p_.goal_position = goal_position;
    p_.scan_target = scan_target;
    p_.view_radius_m = view_radius_m;
  }
  size_t knnQueries() const { return queries_; }
  size_t knnCacheHits() const { return cache_ ? cache_->hits() : 0; }

 private:
  void nearest(const Eigen::VectorXd& q, size_t k);
  const robot::RobotModel& m_;
  const robot::CollisionMap* map_;
  ControllerParams p_;
  int cam_;
  std::vector<std::uint32_t> idx_;
  std::vector<float> dist_;
  std::vector<Eigen::VectorXd> nb_;
  std::unique_ptr<robot::KnnCache> cache_;
  size_t queries_ = 0;
};

/// The joint velocity sent at the next period: the command scaled uniformly into
/// |v_i| <= vmax_i (direction kept), then approached from prev by the largest uniform step
/// with |v_i - prev_i| <= amax_i dt. Both limits hold on every joint when prev does
/// (|prev_i| <= vmax_i, true for every output of this function).
Eigen::VectorXd limitVelocity(const Eigen::VectorXd& qdot, const Eigen::VectorXd& qdot_prev,
                              const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax, double dt);

enum class Outcome { kReached, kSelfCollision, kLowManipulability, kJointLimit, kStalled };
std::string outcomeName(Outcome o);

struct SimulationParams {
  double max_time_s = 30.0;
  double goal_tolerance_m = 0.005;
  double look_tolerance_rad = 0.05;
  double min_manipulability = 0.02;  ///< abort threshold (same as the map's)
  double stall_speed_m_s = 1e-4;     ///< camera slower than this for stall_time_s = stalled
  double stall_time_s = 2.0;
  int record_every = 10;  ///< trajectory samples every N steps
};

struct Simulation {
  Outcome outcome = Outcome::kStalled;
  int steps = 0;
  double min_distance_rad = 1e9;  ///< minimum distance to the invalid set on the way
  std::vector<double> t;
  std::vector<Eigen::VectorXd> q, qdot;
  std::vector<Eigen::Vector3d> camera;
  double max_step_seconds = 0, mean_step_seconds = 0;  ///< wall-clock per control step (incl. the k-NN query)
  double mean_step_cpu_seconds = 0;                    ///< thread CPU time per step (robust to a loaded machine)
  double median_step_cpu_seconds = 0;
  double p99_step_cpu_seconds = 0, max_step_cpu_seconds = 0;
  size_t knn_queries = 0, knn_cache_hits = 0;  ///< k-NN queries and those the cache answered
};

/// Kinematic simulator: q += qdot dt at the control rate with the limits enforced.
Simulation simulate(const robot::RobotModel& m, Controller& c, const Eigen::VectorXd& q0, const SimulationParams& sp);

}  // namespace probgrasp::control
