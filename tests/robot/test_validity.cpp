// The exact validity of a full joint vector (validity.hpp) against the map's 6-D definition.
#include <gtest/gtest.h>

#include <cmath>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"
#include "probgrasp/robot/validity.hpp"
#include "robot_test_util.hpp"

using namespace probgrasp::robot;
using probgrasp::robot::test::panda;

namespace {
// Uniform within the limits shrunk by `inset` (so the joint-limit rule does not fire).
Eigen::VectorXd insetRandom(const RobotModel& m, probgrasp::Rng& rng, double inset) {
  Eigen::VectorXd q(m.dof());
  for (int j = 0; j < m.dof(); ++j)
    q[j] = probgrasp::uniform(rng, m.joints[j].lower_rad + inset, m.joints[j].upper_rad - inset);
  return q;
}
}  // namespace

TEST(Validity, NearJointLimitIsTheMarginRuleOnTheChosenJoints) {
  const RobotModel& m = panda();
  Eigen::VectorXd q = m.ready;
  EXPECT_FALSE(nearJointLimit(m, q, 0.05));
  q[6] = m.joints[6].upper_rad - 0.049;  // inside the margin of joint 7 only
  EXPECT_TRUE(nearJointLimit(m, q, 0.05));
  EXPECT_TRUE(nearJointLimit(m, q, 0.05, 7));
  EXPECT_FALSE(nearJointLimit(m, q, 0.05, 6));
  EXPECT_FALSE(nearJointLimit(m, q, 0.048));
  q[6] = m.joints[6].upper_rad + 0.3;  // outside the range
  EXPECT_TRUE(nearJointLimit(m, q, 0.0));
  q = m.ready;
  q[0] = m.joints[0].lower_rad + 0.02;
  EXPECT_TRUE(nearJointLimit(m, q, 0.05, 1));
  EXPECT_THROW(nearJointLimit(m, q.head(6), 0.05), probgrasp::UsageError);  // 6 values, 7 joints asked
  EXPECT_NO_THROW(nearJointLimit(m, q.head(6), 0.05, 6));
}

TEST(Validity, ReadyPoseIsValid) {
  const RobotModel& m = panda();
  EXPECT_EQ(solutionInvalidityReasons(m, CollisionMapParams{}, m.ready), 0u);
  EXPECT_THROW(solutionInvalidityReasons(m, CollisionMapParams{}, m.ready.head(6)), probgrasp::UsageError);
}

// A configuration deep inside a self-collision region: capsules interpenetrating by more
// than 5 cm and every +-0.05 rad neighbour along each joint colliding too.
TEST(Validity, DeepSelfCollisionIsRejected) {
  const RobotModel& m = panda();
  const SelfCollisionChecker checker(m);
  const CollisionMapParams p;
  probgrasp::Rng rng = probgrasp::makeRng(14, 2);
  int found = 0;
  for (int t = 0; t < 200000 && found < 5; ++t) {
    const Eigen::VectorXd q = insetRandom(m, rng, 0.2);
    if (checker.check(q).min_distance_m > -0.05) continue;
    bool deep = true;
    for (int j = 0; j < m.dof() && deep; ++j)
      for (double s : {-0.05, 0.05}) {
        Eigen::VectorXd n = q;
        n[j] += s;
        deep = deep && checker.check(n).colliding();
      }
    if (!deep) continue;
    ++found;
    const unsigned r = solutionInvalidityReasons(m, p, q);
    EXPECT_TRUE(r & kSelfCollision);
    EXPECT_FALSE(r & kNearJointLimit);
    EXPECT_TRUE(solutionInvalid(m, p, q));
  }
  EXPECT_EQ(found, 5) << "no deep self-collision configuration found";
}

// Joint 7 beyond its limit: rejected although q1-q6 (what the map sees) are fine.
TEST(Validity, JointSevenLimitIsChecked) {
  const RobotModel& m = panda();
  CollisionMapParams p;
  for (double q7 : {m.joints[6].upper_rad + 0.1, m.joints[6].lower_rad - 0.1, m.joints[6].upper_rad - 0.01}) {
    Eigen::VectorXd q = m.ready;
    q[6] = q7;
    EXPECT_TRUE(solutionInvalidityReasons(m, p, q) & kNearJointLimit) << q7;
    EXPECT_FALSE(configurationInvalid(m, p, q.head(6))) << q7;
    EXPECT_FALSE(configurationInvalid(m, p, q)) << q7;  // the map ignores joint 7 whatever it gets
  }
}

// The wrist angle decides whether the hand / link 7 hit the upper arm: brute force over q7
// for random q1-q6 finds configurations that collide at their own q7 while the map-style
// check (q7 = ready) passes them. The colliding pair must involve a capsule that turns
// with joint 7.
TEST(Validity, WristAngleCollisionIsCheckedAtTheRealQ7) {
  const RobotModel& m = panda();
  const CollisionMapParams p;  // fixed_last_joint_rad NaN: the ready value
  const SelfCollisionChecker checker(m);
  probgrasp::Rng rng = probgrasp::makeRng(14, 3);
  int found = 0;
  for (int t = 0; t < 20000 && found < 3; ++t) {
    Eigen::VectorXd q = insetRandom(m, rng, 0.1);
    if (configurationInvalid(m, p, q.head(6))) continue;
    for (double q7 = m.joints[6].lower_rad + 0.1; q7 <= m.joints[6].upper_rad - 0.1; q7 += 0.05) {
      q[6] = q7;
      const CollisionReport rep = checker.check(q);
      if (!rep.colliding()) continue;
      const auto [a, b] = m.collision_pairs[static_cast<size_t>(rep.pair)];
      EXPECT_TRUE(m.capsules[static_cast<size_t>(a)].frame >= 7 || m.capsules[static_cast<size_t>(b)].frame >= 7);
      EXPECT_TRUE(solutionInvalidityReasons(m, p, q) & kSelfCollision);
      EXPECT_FALSE(configurationInvalid(m, p, q.head(6)));
      ++found;
      break;
    }
  }
  EXPECT_EQ(found, 3) << "no wrist-angle collision found";
}

// The table plane is its own reason, in both definitions.
TEST(Validity, TablePlaneIsItsOwnReason) {
  const RobotModel& m = panda();
  CollisionMapParams p;
  const Eigen::Vector3d flange = framePose(m, m.ready, m.flangeId()).translation();
  p.table_height_m = flange.z() - 0.02;  // above the lowest capsule
  const unsigned r = solutionInvalidityReasons(m, p, m.ready);
  EXPECT_EQ(r, static_cast<unsigned>(kTableContact));
  EXPECT_EQ(invalidityReasons(m, p, m.ready.head(6)), static_cast<unsigned>(kTableContact));
  p.table_height_m = -0.5;
  EXPECT_EQ(solutionInvalidityReasons(m, p, m.ready), 0u);
}

// Manipulability is evaluated at the given q and frame: a stretched arm is singular.
TEST(Validity, SingularConfigurationIsRejected) {
  const RobotModel& m = panda();
  Eigen::VectorXd q = m.ready;
  q[1] = 0.0;
  q[3] = m.joints[3].upper_rad - 0.06;  // nearly straight elbow
  q[5] = m.joints[5].lower_rad + 0.06;  // nearly straight wrist
  const CollisionMapParams p;
  const double w = manipulability(jacobian(m, q, m.flangeId()));
  EXPECT_EQ((solutionInvalidityReasons(m, p, q) & kLowManipulability) != 0, w < p.min_manipulability);
  EXPECT_LT(w, p.min_manipulability) << "choose a more singular pose";
}
