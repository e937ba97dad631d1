// The path to the pre-grasp (path_planner.hpp): the straight line when free, RRT-Connect
// around an obstacle with every state on the path collision-free by an independent check
// (sampled capsule axes against the box in closed form, checked densely), no path when the
// goal is enclosed, same seed -> same path, the pre-grasp's IK goal.
#include <gtest/gtest.h>

#include <cmath>

#include "probgrasp/geometry/procedural.hpp"
#include "probgrasp/grasp/gripper.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"
#include "probgrasp/sim/path_planner.hpp"
#include "sim_test_robot.hpp"

namespace probgrasp::sim {
namespace {

using test::panda;

Eigen::VectorXd readyWithJoint1(double q1) {
  Eigen::VectorXd q = panda().ready;
  q[0] = q1;
  return q;
}

struct Box {
  Transform T;
  Eigen::Vector3d size;
};

// Independent of FCL: distance of a point to a solid oriented box (closed form).
double pointBoxDistance(const Box& b, const Eigen::Vector3d& x) {
  const Eigen::Vector3d p = b.T.inverse() * x;
  const Eigen::Vector3d h = 0.5 * b.size;
  const Eigen::Vector3d d = (p.cwiseAbs() - h).cwiseMax(0.0);
  return d.norm();
}

// Every capsule on link 2 and beyond clears the boxes: its axis sampled at 1 mm.
bool independentlyFree(const Eigen::VectorXd& q, const std::vector<Box>& boxes) {
  const robot::RobotModel& m = panda();
  const robot::ChainPoses P = robot::forwardKinematics(m, q);
  const robot::SelfCollisionChecker self(m);
  if (self.checkPairs(P).colliding()) return false;
  for (int c = 0; c < static_cast<int>(m.capsules.size()); ++c) {
    if (m.capsules[static_cast<size_t>(c)].frame < 2) continue;
    Eigen::Vector3d p0, p1;
    self.capsuleInBase(P, c, p0, p1);
    const int n = std::max(1, static_cast<int>(std::ceil((p1 - p0).norm() / 0.001)));
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector3d x = p0 + (p1 - p0) * (static_cast<double>(i) / n);
      for (const Box& b : boxes)
        if (pointBoxDistance(b, x) < m.capsules[static_cast<size_t>(c)].radius_m) return false;
    }
  }
  return true;
}

std::vector<MeshObstacle> meshes(const std::vector<Box>& boxes) {
  std::vector<MeshObstacle> out;
  for (const Box& b : boxes) out.push_back({std::make_shared<TriangleMesh>(geometry::makeBox(b.size)), b.T});
  return out;
}

// A box where the hand passes at q1 = 0 on the way from q1 = -0.9 to q1 = +0.9.
std::vector<Box> obstacleOnTheArc() {
  const robot::RobotModel& m = panda();
  const Eigen::Vector3d hand = robot::framePose(m, readyWithJoint1(0.0), m.frameId("hand")).translation();
  Box b;
  b.T = Transform::Identity();
  b.T.translation() = hand;
  b.size = Eigen::Vector3d(0.12, 0.12, 0.12);
  return {b};
}

TEST(PathPlanner, FreeMotionTakesTheStraightLine) {
  const robot::RobotModel& m = panda();
  const ArmSceneChecker checker(m, {}, Transform::Identity(), Eigen::Vector3d::Zero(), 0.01, 0.02);
  PathParams p;
  const JointPath path = planJointPath(
      m, [&](const Eigen::VectorXd& q) { return checker.valid(q); }, readyWithJoint1(-0.5), readyWithJoint1(0.5), p, 1);
  ASSERT_TRUE(path.found);
  EXPECT_EQ(path.method, "straight");
  ASSERT_EQ(path.waypoints.size(), 2u);
  EXPECT_NEAR(path.length_rad, 1.0, 1e-12);
  EXPECT_EQ(path.iterations, 0);
  // Every checked state: 1 rad at 0.01 rad = 101 states, plus the two ends first.
  EXPECT_EQ(path.validity_checks, 103);
}

TEST(PathPlanner, RrtConnectGoesAroundAnObstacleAndEveryStateIsFree) {
  const robot::RobotModel& m = panda();
  const std::vector<Box> boxes = obstacleOnTheArc();
  const ArmSceneChecker checker(m, meshes(boxes), Transform::Identity(), Eigen::Vector3d::Zero(), 0.01, 0.02);
  const Eigen::VectorXd a = readyWithJoint1(-0.9), b = readyWithJoint1(0.9);
  ASSERT_TRUE(independentlyFree(a, boxes));
  ASSERT_TRUE(independentlyFree(b, boxes));
  ASSERT_FALSE(independentlyFree(readyWithJoint1(0.0), boxes));  // the straight line is blocked
  PathParams p;
  const JointPath path = planJointPath(
      m, [&](const Eigen::VectorXd& q) { return checker.valid(q); }, a, b, p, 11);
  ASSERT_TRUE(path.found) << path.failure;
  EXPECT_EQ(path.method, "rrt_connect");
  ASSERT_GE(path.waypoints.size(), 3u);
  EXPECT_EQ(path.waypoints.front(), a);
  EXPECT_EQ(path.waypoints.back(), b);
  EXPECT_GT(path.iterations, 0);
  // Densely (max 0.002 rad between states), by the independent check.
  const Eigen::VectorXd lo = m.lower(), hi = m.upper();
  int states = 0;
  for (size_t i = 1; i < path.waypoints.size(); ++i) {
    const Eigen::VectorXd& u = path.waypoints[i - 1];
    const Eigen::VectorXd& v = path.waypoints[i];
    const int n = std::max(1, static_cast<int>(std::ceil((v - u).cwiseAbs().maxCoeff() / 0.002)));
    for (int k = 0; k <= n; ++k, ++states) {
      const Eigen::VectorXd q = u + (v - u) * (static_cast<double>(k) / n);
      ASSERT_TRUE(independentlyFree(q, boxes)) << "segment " << i << " state " << k;
      ASSERT_TRUE((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all());
    }
  }
  EXPECT_GT(states, 900);  // at least the 1.8 rad of joint 1
}

TEST(PathPlanner, SameSeedSamePathWhateverRanBefore) {
  const robot::RobotModel& m = panda();
  const std::vector<Box> boxes = obstacleOnTheArc();
  const ArmSceneChecker checker(m, meshes(boxes), Transform::Identity(), Eigen::Vector3d::Zero(), 0.01, 0.02);
  const ValidityFn valid = [&](const Eigen::VectorXd& q) { return checker.valid(q); };
  const Eigen::VectorXd a = readyWithJoint1(-0.9), b = readyWithJoint1(0.9);
  PathParams p;
  const JointPath first = planJointPath(m, valid, a, b, p, 5);
  const JointPath other = planJointPath(m, valid, a, b, p, 6);  // advances any process-wide generator
  const JointPath again = planJointPath(m, valid, a, b, p, 5);
  ASSERT_TRUE(first.found && again.found && other.found);
  ASSERT_EQ(first.waypoints.size(), again.waypoints.size());
  for (size_t i = 0; i < first.waypoints.size(); ++i) EXPECT_EQ(first.waypoints[i], again.waypoints[i]) << i;
  EXPECT_EQ(toJson(first).dump(), toJson(again).dump());
  EXPECT_NE(toJson(first).dump(), toJson(other).dump());  // another seed, other samples
}

// The goal enclosed by an invalid shell in joint space (0.2 < |q - goal| < 0.4): no path,
// whatever the budget, and the planner stops at its iteration budget.
TEST(PathPlanner, EnclosedGoalGivesNoPath) {
  const robot::RobotModel& m = panda();
  const Eigen::VectorXd a = readyWithJoint1(-0.9), b = readyWithJoint1(0.9);
  const ValidityFn valid = [&](const Eigen::VectorXd& q) {
    const double d = (q - b).norm();
    return !(d > 0.2 && d < 0.4);
  };
  PathParams p;
  p.max_iterations = 3000;
  const JointPath path = planJointPath(m, valid, a, b, p, 2);
  EXPECT_FALSE(path.found);
  EXPECT_EQ(path.failure, "budget");
  EXPECT_TRUE(path.waypoints.empty());
  EXPECT_EQ(path.iterations, p.max_iterations + 1);
  // Invalid ends are named.
  EXPECT_EQ(planJointPath(m, valid, a, readyWithJoint1(0.9 - 0.3), p, 2).failure, "goal_invalid");
  EXPECT_EQ(planJointPath(m, valid, readyWithJoint1(0.9 - 0.3), b, p, 2).failure, "start_invalid");
}

// The pre-grasp: 10 cm back along the approach of a grasp above the table; its IK goal is
// the flange pose of the execution's pre-grasp; a pre-grasp inside the table has none.
TEST(PathPlanner, PreGraspGoalIsTheExecutionsPreGrasp) {
  const robot::RobotModel& m = panda();
  const grasp::GripperModel g = grasp::loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs");
  const ArmSceneChecker checker(m, {}, Transform(Eigen::Translation3d(0.5, 0, -0.025)), Eigen::Vector3d(0.8, 0.8, 0.05),
                                0.01, 0.02);
  // Top-down grasp at (0.5, 0, 0.1): approach +z_tcp pointing down.
  Transform T_W_tcp = Transform::Identity();
  T_W_tcp.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T_W_tcp.translation() = Eigen::Vector3d(0.5, 0.0, 0.1);
  PathParams p;
  const Eigen::VectorXd q_stop = m.ready;
  const JointPath path = planPreGraspPath(m, checker, g, T_W_tcp, 0.10, q_stop, p, 4);
  ASSERT_TRUE(path.found) << path.failure;
  const Transform F = robot::framePose(m, path.waypoints.back(), m.flangeId()) * g.T_flange_tcp;
  EXPECT_LT((F.translation() - Eigen::Vector3d(0.5, 0.0, 0.2)).norm(), 1e-4);
  EXPECT_GT(F.linear().col(2).dot(-Eigen::Vector3d::UnitZ()), std::cos(1e-3));
  // The same grasp 25 cm lower: the pre-grasp hand is in the table.
  T_W_tcp.translation().z() = -0.15;
  const JointPath none = planPreGraspPath(m, checker, g, T_W_tcp, 0.10, q_stop, p, 4);
  EXPECT_FALSE(none.found);
  EXPECT_EQ(none.failure, "goal_ik");
}

}  // namespace
}  // namespace probgrasp::sim
