#pragma once
// Analytic self-collision: capsule-capsule distances (segment-segment closest points,
// Ericson, Real-Time Collision Detection 5.1.9) over the model's collision pairs, plus
// optional static obstacles (a table plane). Thesis 4.5.1 condition 2.
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace probgrasp::robot {

/// Distance between segments [p0,p1] and [q0,q1]; optional closest points.
double segmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                              const Eigen::Vector3d& q1, Eigen::Vector3d* cp = nullptr, Eigen::Vector3d* cq = nullptr);

/// Signed surface distance of two capsules (negative = penetration depth).
double capsuleDistance(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, double ra, const Eigen::Vector3d& b0,
                       const Eigen::Vector3d& b1, double rb);

/// A horizontal plane z = height_m in the base frame that capsules on frames >=
/// `first_frame` must stay above (the table; frames below it are mounted on it).
struct PlaneObstacle {
  double height_m = 0.0;
  int first_frame = 2;
};

struct CollisionReport {
  double min_distance_m = std::numeric_limits<double>::infinity();
  int pair = -1;  ///< index into collision_pairs of the closest pair (-1: obstacle or none)
  bool colliding() const { return min_distance_m < 0; }
};

class SelfCollisionChecker {
 public:
  explicit SelfCollisionChecker(const RobotModel& model, std::vector<PlaneObstacle> obstacles = {});

  /// Minimum signed distance over all pairs (and obstacles) at the given poses.
  CollisionReport check(const ChainPoses& poses) const;
  CollisionReport check(const Eigen::VectorXd& q) const;
  /// The collision pairs alone (no obstacles).
  CollisionReport checkPairs(const ChainPoses& poses) const;
  /// Smallest signed distance of a capsule to an obstacle plane (+inf without obstacles).
  double obstacleDistance(const ChainPoses& poses) const;
  /// Signed distance of one collision pair.
  double pairDistance(const ChainPoses& poses, int pair) const;
  /// Capsule endpoints in the base frame.
  void capsuleInBase(const ChainPoses& poses, int capsule, Eigen::Vector3d& p0, Eigen::Vector3d& p1) const;

  const RobotModel& model() const { return model_; }

 private:
  const RobotModel& model_;
  std::vector<PlaneObstacle> obstacles_;
};

}  // namespace probgrasp::robot
