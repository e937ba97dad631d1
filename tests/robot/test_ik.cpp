#include <gtest/gtest.h>

#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/ik.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "robot_test_util.hpp"

using namespace probgrasp::robot;
using probgrasp::robot::test::panda;

// Round trips: FK of a random configuration within limits -> IK from the ready pose ->
// FK again must hit the target within tolerance and stay within limits.
TEST(Ik, PandaRoundTripsAreValid) {
  const RobotModel& m = panda();
  probgrasp::Rng rng = probgrasp::makeRng(21, 0);
  IkParams p;
  p.time_budget_s = 0.05;    // generous: validity, not time, is tested here
  p.cpu_time_budget = true;  // preemption on a loaded machine must not eat the budget
  int ok = 0;
  const int n = 300;
  for (int t = 0; t < n; ++t) {
    const Eigen::VectorXd q = randomConfiguration(m, rng);
    const Eigen::Isometry3d T = framePose(m, q, m.flangeId());
    p.seed = static_cast<std::uint64_t>(t);
    const IkResult r = solveIk(m, T, m.ready, p);
    if (!r.ok) continue;
    ++ok;
    const Eigen::Isometry3d T2 = framePose(m, r.q, m.flangeId());
    ASSERT_LT((T2.translation() - T.translation()).norm(), 1.1e-5);
    ASSERT_LT(Eigen::AngleAxisd(T2.linear() * T.linear().transpose()).angle(), 1.1e-4);
    for (int i = 0; i < 7; ++i) {
      ASSERT_GE(r.q[i], m.joints[i].lower_rad);
      ASSERT_LE(r.q[i], m.joints[i].upper_rad);
    }
  }
  EXPECT_GE(ok, 0.995 * n);  // issue 6 target: 99 % (measured 100 % on 10000 poses)
}

TEST(Ik, DistanceModePrefersSolutionsNearTheSeed) {
  const RobotModel& m = panda();
  probgrasp::Rng rng = probgrasp::makeRng(22, 0);
  IkParams speed, dist;
  dist.mode = IkMode::kDistance;
  dist.time_budget_s = 0.01;
  double sum_speed = 0, sum_dist = 0;
  for (int t = 0; t < 20; ++t) {
    const Eigen::VectorXd q = randomConfiguration(m, rng);
    Eigen::VectorXd seed = q;
    for (int i = 0; i < 7; ++i) seed[i] += 0.3 * (probgrasp::uniform01(rng) - 0.5);
    const Eigen::Isometry3d T = framePose(m, q, m.flangeId());
    const IkResult a = solveIk(m, T, seed, speed), b = solveIk(m, T, seed, dist);
    ASSERT_TRUE(b.ok);
    if (a.ok) sum_speed += (a.q - seed).norm();
    sum_dist += (b.q - seed).norm();
    if (a.ok) {
      EXPECT_LE((b.q - seed).norm(), (a.q - seed).norm() + 1e-9);
    }
  }
  EXPECT_LE(sum_dist, sum_speed + 1e-9);
}

TEST(Ik, UnreachableTargetFails) {
  const RobotModel& m = panda();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(2.0, 0, 0.5);
  IkParams p;
  p.time_budget_s = 0.002;
  EXPECT_FALSE(solveIk(m, T, m.ready, p).ok);
}
