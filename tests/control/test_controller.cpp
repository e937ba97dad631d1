#include <gtest/gtest.h>

#include <cmath>

#include "probgrasp/control/controller.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/kinematics.hpp"

using namespace probgrasp::control;
using namespace probgrasp::robot;

namespace {
const RobotModel& panda() {
  static const RobotModel m = loadRobot("panda", std::string(PROBGRASP_SOURCE_DIR) + "/configs");
  return m;
}
}  // namespace

TEST(Controller, ActivationLimitsAndMonotone) {
  const double thr = 0.3;
  EXPECT_DOUBLE_EQ(activation(0.5, thr), 1.0);
  EXPECT_DOUBLE_EQ(activation(thr, thr), 1.0);
  EXPECT_DOUBLE_EQ(activation(0.0, thr), 0.0);
  EXPECT_DOUBLE_EQ(activation(-0.1, thr), 0.0);
  EXPECT_NEAR(activation(0.15, thr), 0.5, 1e-12);  // x = 1/2: tanh(0) (eq 88 symmetric)
  double prev = 0;
  for (int i = 0; i <= 300; ++i) {
    const double a = activation(i * 0.001, thr);
    EXPECT_GE(a, prev - 1e-15);
    EXPECT_TRUE(std::isfinite(a));
    prev = a;
  }
  EXPECT_NEAR(activation(thr - 1e-9, thr), 1.0, 1e-6);
  EXPECT_NEAR(activation(1e-9, thr), 0.0, 1e-6);
}

TEST(Controller, NullSpaceProjectorAnnihilatesReducedJacobian) {
  const RobotModel& m = panda();
  probgrasp::Rng rng = probgrasp::makeRng(41, 0);
  for (int t = 0; t < 20; ++t) {
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) q[i] = probgrasp::uniform(rng, m.joints[i].lower_rad, m.joints[i].upper_rad);
    const ChainPoses P = forwardKinematics(m, q);
    const int cam = m.frameId("camera");
    const Eigen::MatrixXd Jr = reducedJacobian(jacobian(m, P, cam), P.T_B_frame[cam].linear());
    if (manipulability(Jr) < 1e-3) continue;
    const Eigen::MatrixXd Jp = pseudoInverse(Jr, 0.0);
    const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(7, 7) - Jp * Jr;
    EXPECT_LT((Jr * N).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((N * N - N).cwiseAbs().maxCoeff(), 1e-9);  // projector
    // Reduced J rows: omega_x, omega_y in the camera frame.
    const Eigen::MatrixXd J = jacobian(m, P, cam);
    const Eigen::Matrix3d R = P.T_B_frame[cam].linear();
    const Eigen::VectorXd qd = Eigen::VectorXd::Random(7);
    const Eigen::Vector3d w_c = R.transpose() * (J.bottomRows(3) * qd);
    EXPECT_NEAR((Jr * qd)[3], w_c.x(), 1e-12);
    EXPECT_NEAR((Jr * qd)[4], w_c.y(), 1e-12);
  }
}

// The projector used by eq 89 with joint 7 frozen (the map does not cover it): still in the
// null space of the reduced Jacobian, a projector, joint 7 untouched; with every joint
// mapped it is I - J# J.
TEST(Controller, MappedNullSpaceFreezesUnmappedJoints) {
  const RobotModel& m = panda();
  probgrasp::Rng rng = probgrasp::makeRng(42, 0);
  int tested = 0;
  for (int t = 0; t < 40; ++t) {
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) q[i] = probgrasp::uniform(rng, m.joints[i].lower_rad, m.joints[i].upper_rad);
    const ChainPoses P = forwardKinematics(m, q);
    const int cam = m.frameId("camera");
    const Eigen::MatrixXd Jr = reducedJacobian(jacobian(m, P, cam), P.T_B_frame[cam].linear());
    if (manipulability(Jr.leftCols(6)) < 1e-3) continue;
    ++tested;
    const Eigen::MatrixXd N6 = mappedNullSpace(Jr, 6, 0.0);
    EXPECT_LT((Jr * N6).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((N6 * N6 - N6).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(N6.row(6).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(N6.col(6).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_GT(N6.trace(), 0.5);  // a 5x6 Jacobian leaves a 1-D null space: trace 1
    const Eigen::MatrixXd N7 = mappedNullSpace(Jr, 7, 0.0);
    const Eigen::MatrixXd ref = Eigen::MatrixXd::Identity(7, 7) - pseudoInverse(Jr, 0.0) * Jr;
    EXPECT_LT((N7 - ref).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_GT(tested, 10);
}

TEST(Controller, RepulsionIncreasesDistanceToNearestInvalid) {
  probgrasp::Rng rng = probgrasp::makeRng(42, 0);
  for (int t = 0; t < 50; ++t) {
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) q[i] = probgrasp::uniform(rng, -1, 1);
    std::vector<Eigen::VectorXd> nb;
    for (int k = 0; k < 10; ++k) {
      Eigen::VectorXd c = q.head(6);
      for (int i = 0; i < 6; ++i) c[i] += probgrasp::uniform(rng, 0.05, 0.4);  // all on one side
      nb.push_back(c);
    }
    const Eigen::VectorXd g = repulsiveDirection(q, nb);
    EXPECT_EQ(g[6], 0.0);
    auto nearest = [&](const Eigen::VectorXd& x) {
      double d = 1e9;
      for (const auto& c : nb) d = std::min(d, (x.head(6) - c).norm());
      return d;
    };
    const Eigen::VectorXd q2 = q + 1e-4 * g / g.norm();
    EXPECT_GT(nearest(q2), nearest(q));
    // Against finite differences of H = mean 1/||q - q_c||: g = -grad H.
    auto H = [&](const Eigen::VectorXd& x) {
      double h = 0;
      for (const auto& c : nb) h += 1.0 / (x.head(6) - c).norm();
      return h / nb.size();
    };
    for (int i = 0; i < 6; ++i) {
      Eigen::VectorXd a = q, b = q;
      a[i] += 1e-6;
      b[i] -= 1e-6;
      EXPECT_NEAR(-(H(a) - H(b)) / 2e-6, g[i], 1e-4 * std::max(1.0, std::abs(g[i])));
    }
  }
}

TEST(Controller, LookAtAndViewSphere) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Target straight ahead: no rotation.
  EXPECT_LT(lookAtAngular(T, Eigen::Vector3d(0, 0, 2)).norm(), 1e-12);
  // Target along +x in the camera frame: rotate about +y by 90 deg.
  const Eigen::Vector3d w = lookAtAngular(T, Eigen::Vector3d(1, 0, 0));
  EXPECT_NEAR(w.y(), M_PI / 2, 1e-12);
  EXPECT_NEAR(w.x(), 0, 1e-12);
  ControllerParams p;
  p.scan_target = Eigen::Vector3d::Zero();
  p.view_radius_m = 0.3;
  p.goal_position = Eigen::Vector3d(0, 0, -1);  // straight through the sphere
  p.dt_s = 0.01;
  const Eigen::Vector3d cam(0, 0.0001, 0.3002);
  const Eigen::Vector3d v = attractiveLinear(cam, p);
  EXPECT_GE(v.dot((cam - p.scan_target).normalized()), -1e-12);  // no inward component
  p.view_radius_m = 0;
  EXPECT_NEAR(attractiveLinear(cam, p).norm(), p.linear_speed_m_s, 1e-12);
}

TEST(Controller, VelocityAndAccelerationLimitsNeverExceeded) {
  const RobotModel& m = panda();
  probgrasp::Rng rng = probgrasp::makeRng(43, 0);
  const Eigen::VectorXd vmax = m.maxVelocity(), amax = m.maxAcceleration();
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(7);
  for (int t = 0; t < 2000; ++t) {
    Eigen::VectorXd cmd(7);
    for (int i = 0; i < 7; ++i) cmd[i] = probgrasp::uniform(rng, -50, 50);
    const Eigen::VectorXd v = limitVelocity(cmd, prev, vmax, amax, 0.001);
    for (int i = 0; i < 7; ++i) {
      ASSERT_LE(std::abs(v[i]), vmax[i] + 1e-12);
      ASSERT_LE(std::abs(v[i] - prev[i]), amax[i] * 0.001 + 1e-12);
    }
    prev = v;
  }
}

namespace {
void expectWithinLimits(const Eigen::VectorXd& v, const Eigen::VectorXd& prev, const Eigen::VectorXd& vmax,
                        const Eigen::VectorXd& amax, double dt) {
  for (int i = 0; i < v.size(); ++i) {
    EXPECT_LE(std::abs(v[i]), vmax[i] * (1 + 1e-12)) << "velocity, joint " << i + 1;
    EXPECT_LE(std::abs(v[i] - prev[i]), amax[i] * dt * (1 + 1e-12)) << "acceleration, joint " << i + 1;
  }
}
}  // namespace

// Saturation: the command (50, -50, 0, ...) with the previous velocity at the maximum of
// every joint. Clamping per joint and then scaling uniformly slowed joints 3-7 by more than
// their acceleration allows (joint 3: 0.025 rad/s in one 1 ms period, limit 0.010).
TEST(Controller, SaturatedCommandKeepsBothLimitsOnEveryJoint) {
  const RobotModel& m = panda();
  const Eigen::VectorXd vmax = m.maxVelocity(), amax = m.maxAcceleration();
  const double dt = 0.001;
  Eigen::VectorXd prev = vmax;
  prev[1] = -vmax[1];
  Eigen::VectorXd cmd = Eigen::VectorXd::Zero(7);
  cmd[0] = 50;
  cmd[1] = -50;
  Eigen::VectorXd v = limitVelocity(cmd, prev, vmax, amax, dt);
  expectWithinLimits(v, prev, vmax, amax, dt);
  // Held for many periods, the velocity converges to the command scaled into the box.
  for (int t = 0; t < 2000; ++t) {
    const Eigen::VectorXd next = limitVelocity(cmd, v, vmax, amax, dt);
    expectWithinLimits(next, v, vmax, amax, dt);
    v = next;
  }
  const Eigen::VectorXd u = cmd * std::min(vmax[0] / 50, vmax[1] / 50);
  EXPECT_LT((v - u).norm(), 1e-12);
  // The same from random saturating states: previous velocities anywhere in the box
  // (many at a limit), commands up to 25x the limit.
  probgrasp::Rng rng = probgrasp::makeRng(44, 0);
  for (int t = 0; t < 5000; ++t) {
    Eigen::VectorXd p0(7), c(7);
    for (int i = 0; i < 7; ++i) {
      const double r = probgrasp::uniform(rng, -1, 1);
      p0[i] = (t % 2 ? r : (r < 0 ? -1.0 : 1.0)) * vmax[i];
      c[i] = probgrasp::uniform(rng, -25, 25) * vmax[i];
    }
    expectWithinLimits(limitVelocity(c, p0, vmax, amax, dt), p0, vmax, amax, dt);
  }
}

// Unconstrained commands pass unchanged; from rest the direction of the command is kept.
TEST(Controller, LimitVelocityKeepsFeasibleCommandsAndDirection) {
  const RobotModel& m = panda();
  const Eigen::VectorXd vmax = m.maxVelocity(), amax = m.maxAcceleration();
  const double dt = 0.001;
  Eigen::VectorXd prev = 0.5 * vmax;
  Eigen::VectorXd cmd = prev + 0.5 * amax * dt;
  EXPECT_LT((limitVelocity(cmd, prev, vmax, amax, dt) - cmd).norm(), 1e-15);
  prev.setZero();
  cmd << 50, -20, 3, 0, 1, -7, 2;
  const Eigen::VectorXd v = limitVelocity(cmd, prev, vmax, amax, dt);
  EXPECT_NEAR(v.normalized().dot(cmd.normalized()), 1.0, 1e-12);
  // The acceleration-bound joint uses its whole budget: joint 1 here.
  EXPECT_NEAR(std::abs(v[0]), amax[0] * dt, 1e-15);
}

TEST(Controller, SimulatorRespectsLimitsAndReachesAnEasyGoal) {
  const RobotModel& m = panda();
  ControllerParams p;
  p.alpha = 0;  // attractive only: no map needed
  const int cam = m.frameId("camera");
  const Eigen::Isometry3d T0 = framePose(m, m.ready, cam);
  p.scan_target = T0 * Eigen::Vector3d(0, 0, 0.4);
  p.goal_position = T0.translation() + Eigen::Vector3d(0.03, 0.03, -0.02);
  Controller c(m, nullptr, p);
  SimulationParams sp;
  sp.max_time_s = 5;
  sp.record_every = 1;
  const Simulation s = simulate(m, c, m.ready, sp);
  EXPECT_EQ(s.outcome, Outcome::kReached);
  for (size_t i = 1; i < s.qdot.size(); ++i)
    for (int j = 0; j < 7; ++j) {
      ASSERT_LE(std::abs(s.qdot[i][j]), m.joints[j].max_velocity_rad_s + 1e-12);
      ASSERT_LE(std::abs(s.qdot[i][j] - s.qdot[i - 1][j]), m.joints[j].max_acceleration_rad_s2 * p.dt_s + 1e-9);
    }
}

// The neighbour cache (robot::KnnCache) is exact, so a run with it must follow the run that
// queries the KD-tree every step (up to the summation order of equal neighbour sets), for
// both laws, while answering most steps from the cache.
TEST(Controller, KnnCacheRunMatchesTreeQueryRun) {
  const RobotModel& m = panda();
  CollisionMapParams mp;
  mp.step_rad = 15.0 * M_PI / 180.0;
  mp.region_lower_rad = {-0.6, -1.77, -0.5, -3.08, -0.5, -0.02};
  mp.region_upper_rad = {0.6, 0.2, 0.5, -1.5, 0.5, 3.76};
  mp.leaf_size = 8;
  const CollisionMap map = buildCollisionMap(m, mp);
  ASSERT_GT(map.size(), 500u);
  for (Law law : {Law::kProposed, Law::kPotentialField}) {
    ControllerParams p;
    p.law = law;
    p.alpha = 0.1;
    p.k = 100;
    const int cam = m.frameId("camera");
    const Eigen::Isometry3d T0 = framePose(m, m.ready, cam);
    p.scan_target = T0 * Eigen::Vector3d(0, 0, 0.4);
    p.goal_position = T0.translation() + Eigen::Vector3d(0.08, -0.05, -0.05);
    SimulationParams sp;
    sp.max_time_s = 1.0;
    sp.record_every = 1;
    ControllerParams p_tree = p;
    p_tree.knn_cache = 0;
    p.knn_cache = 400;
    Controller with_cache(m, &map, p), tree_only(m, &map, p_tree);
    const Simulation a = simulate(m, with_cache, m.ready, sp), b = simulate(m, tree_only, m.ready, sp);
    ASSERT_EQ(a.steps, b.steps) << lawName(law);
    ASSERT_EQ(a.q.size(), b.q.size());
    for (size_t i = 0; i < a.q.size(); ++i)
      ASSERT_LT((a.q[i] - b.q[i]).norm(), 1e-9) << lawName(law) << " sample " << i;
    EXPECT_DOUBLE_EQ(a.min_distance_rad, b.min_distance_rad);
    EXPECT_EQ(a.knn_queries, static_cast<size_t>(a.steps));
    EXPECT_EQ(b.knn_cache_hits, 0u);
    EXPECT_GT(a.knn_cache_hits, a.knn_queries * 9 / 10) << lawName(law);
  }
}
