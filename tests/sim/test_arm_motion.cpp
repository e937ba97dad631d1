// The loop's arm (arm_motion.hpp): the controller at 1 kHz keeps the joint position,
// velocity and acceleration limits in a saturating case, the camera is the arm's forward
// kinematics, the start IK puts the camera on the requested pose.
#include <gtest/gtest.h>

#include <cmath>

#include "probgrasp/core/look_at.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/validity.hpp"
#include "probgrasp/sim/arm_motion.hpp"
#include "sim_test_robot.hpp"

namespace probgrasp::sim {
namespace {

using test::panda;

TEST(ArmMotion, PositionBoundIsTheBrakingDistance) {
  // Joint 0 at 0.1 rad below its upper limit, a = 2: v <= sqrt(2 a d) = sqrt(0.4).
  const Eigen::VectorXd lower = Eigen::VectorXd::Constant(2, -1.0), upper = Eigen::VectorXd::Constant(2, 1.0);
  const Eigen::VectorXd amax = Eigen::VectorXd::Constant(2, 2.0);
  Eigen::VectorXd q(2), v(2);
  q << 0.9, 0.0;
  v << 5.0, -5.0;
  const Eigen::VectorXd w = limitToPositions(v, q, lower, upper, amax, 0.001);
  EXPECT_NEAR(w[0], std::sqrt(0.4), 1e-12);
  EXPECT_NEAR(w[1], -2.0, 1e-12);  // sqrt(2 * 2 * 1)
  // At the limit nothing further out; inwards is free.
  q << 1.0, -1.0;
  v << 1.0, -1.0;
  EXPECT_EQ(limitToPositions(v, q, lower, upper, amax, 0.001), Eigen::VectorXd::Zero(2));
  v << -0.5, 0.5;
  EXPECT_EQ(limitToPositions(v, q, lower, upper, amax, 0.001), v);
  // Within one period of the limit: no step beyond it (d / dt).
  q << 1.0 - 1e-7, 0.0;
  v << 1.0, 0.0;
  EXPECT_NEAR(limitToPositions(v, q, lower, upper, amax, 0.001)[0], 1e-4, 1e-12);
}

// A goal 2 m up at 3 m/s: the arm stretches up at its velocity limits and the elbow (joint
// 4, upper limit -0.07 rad short of straight) runs into its position limit; every 1 kHz
// step must keep all three limits.
TEST(ArmMotion, SaturatingRunKeepsEveryLimitAt1kHz) {
  const robot::RobotModel& m = panda();
  ArmParams ap;
  const double dt = 0.001;
  ArmMotion arm(m, nullptr, ap.controller(dt, 3.0), m.ready);
  const Eigen::VectorXd lo = m.lower(), hi = m.upper(), vmax = m.maxVelocity(), amax = m.maxAcceleration();
  const Eigen::Vector3d goal(0.1, 0.0, 2.0), target(0.1, 0.0, 3.0);
  Eigen::VectorXd prev = arm.qdot();
  double max_v_ratio = 0;
  for (int k = 0; k < 4000; ++k) {
    arm.step(goal, target, 0.0, dt);
    const Eigen::VectorXd& q = arm.q();
    const Eigen::VectorXd& v = arm.qdot();
    for (int j = 0; j < m.dof(); ++j) {
      ASSERT_GE(q[j], lo[j]) << "step " << k << " joint " << j;
      ASSERT_LE(q[j], hi[j]) << "step " << k << " joint " << j;
      ASSERT_LE(std::abs(v[j]), vmax[j] * (1 + 1e-12)) << "step " << k << " joint " << j;
      ASSERT_LE(std::abs(v[j] - prev[j]), amax[j] * dt * (1 + 1e-9)) << "step " << k << " joint " << j;
      max_v_ratio = std::max(max_v_ratio, std::abs(v[j]) / vmax[j]);
    }
    prev = v;
    // The camera is the arm's forward kinematics.
    if (k % 500 == 0) {
      ASSERT_TRUE(arm.cameraPose().isApprox(robot::framePose(m, q, m.frameId("camera")), 1e-12));
    }
  }
  // It did saturate: a joint at its velocity limit, the limiters active, a joint at a limit.
  EXPECT_GT(max_v_ratio, 0.999);
  EXPECT_GT(arm.stats().velocity_or_acceleration_bound, 100);
  EXPECT_GT(arm.stats().position_bound, 0);
  EXPECT_LT(arm.stats().min_limit_distance_rad, 1e-3);
  EXPECT_EQ(arm.stats().steps, 4000);
}

// Eq 81-83 at 5 cm/s: the camera reaches a goal 6 cm away in about 6 / 5 s (plus the slow
// ramp within 2 cm of the goal), never faster than 5 cm/s, looking at the target.
TEST(ArmMotion, AttractiveMotionReachesTheGoalAtTheLinearSpeedWithLookAt) {
  const robot::RobotModel& m = panda();
  ArmParams ap;
  const double dt = 0.001;
  ArmMotion arm(m, nullptr, ap.controller(dt, 0.05), m.ready);
  const Transform T0 = arm.cameraPose();
  const Eigen::Vector3d target = T0 * Eigen::Vector3d(0, 0, 0.4);
  const Eigen::Vector3d goal = T0.translation() + Eigen::Vector3d(0.0, 0.06, 0.0);
  Eigen::Vector3d prev = T0.translation();
  double max_speed = 0;
  for (int k = 0; k < 3000; ++k) {
    arm.step(goal, target, 0.0, dt);
    const Eigen::Vector3d p = arm.cameraPose().translation();
    max_speed = std::max(max_speed, (p - prev).norm() / dt);
    prev = p;
  }
  EXPECT_LT((arm.cameraPose().translation() - goal).norm(), 2e-3);
  EXPECT_LT(max_speed, 0.05 * 1.02);
  EXPECT_GT(max_speed, 0.05 * 0.9);
  const Eigen::Vector3d axis = arm.cameraPose().linear().col(2);
  const Eigen::Vector3d to_target = (target - arm.cameraPose().translation()).normalized();
  EXPECT_LT(std::acos(std::clamp(axis.dot(to_target), -1.0, 1.0)), 0.02);
}

TEST(ArmMotion, StartConfigurationPutsTheCameraOnThePose) {
  const robot::RobotModel& m = panda();
  // 0.5 m from a target at (0.5, 0, 0.06), 30 deg from the vertical, from the robot's side.
  const Eigen::Vector3d c(0.5, 0.0, 0.06);
  const double t = 30 * M_PI / 180;
  const Transform T = lookAt(c + 0.5 * Eigen::Vector3d(-std::sin(t), 0, std::cos(t)), c);
  robot::CollisionMapParams validity;
  validity.table_height_m = 0.0;
  const auto q = cameraConfiguration(m, T, validity, 3);
  ASSERT_TRUE(q);
  const Transform F = robot::framePose(m, *q, m.frameId("camera"));
  EXPECT_LT((F.translation() - T.translation()).norm(), 1e-4);
  EXPECT_GT(F.linear().col(2).dot(T.linear().col(2)), std::cos(1e-3));
  EXPECT_EQ(robot::solutionInvalidityReasons(m, validity, *q), 0u);
  // Same seed, same configuration.
  EXPECT_EQ(*cameraConfiguration(m, T, validity, 3), *q);
}

// The sim's default start (50 deg, 0.45 m, robot's side) is beyond the Panda's joint limits:
// the start moves on the look-at ray to the nearest reachable candidate, still looking at
// the target.
TEST(ArmMotion, UnreachableStartMovesToTheNearestReachableView) {
  const robot::RobotModel& m = panda();
  const Eigen::Vector3d c(0.5, 0.0, 0.06);
  const double t = 50 * M_PI / 180;
  const Transform T = lookAt(c + 0.45 * Eigen::Vector3d(-std::sin(t), 0, std::cos(t)), c);
  robot::CollisionMapParams validity;
  validity.table_height_m = 0.0;
  ArmParams ap;
  EXPECT_FALSE(cameraConfiguration(m, T, validity, 3, ap.start_rolls, ap.start_ik_budget_s));
  const auto s = armStart(m, T, c, validity, ap, 3);
  ASSERT_TRUE(s);
  EXPECT_GT(s->retreat_m + std::abs(s->tilt_deg), 0.0);
  const Eigen::Vector3d eye = s->T_W_C.translation();
  EXPECT_NEAR((eye - c).norm(), 0.45 + s->retreat_m, 1e-4);
  const double theta = std::acos((eye - c).normalized().z()) * 180 / M_PI;
  EXPECT_NEAR(theta, 50 + s->tilt_deg, 0.01);
  EXPECT_GT(s->T_W_C.linear().col(2).dot((c - eye).normalized()), std::cos(1e-3));
  EXPECT_EQ(robot::solutionInvalidityReasons(m, validity, s->q), 0u);
}

}  // namespace
}  // namespace probgrasp::sim
