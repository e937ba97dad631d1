// The Jaco models against Kinova's published DH parameters, computed here independently
// (the classic DH product written out from the published D values, not from the YAML).
#include <gtest/gtest.h>

#include <cmath>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "robot_test_util.hpp"

using namespace probgrasp::robot;
using probgrasp::robot::test::configDir;

namespace {
// Classic DH: Rz(theta) Tz(d) Tx(a) Rx(alpha), as a 4x4 written out.
Eigen::Matrix4d dh(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Matrix4d T;
  T << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,   //
      0, sa, ca, d,                    //
      0, 0, 0, 1;
  return T;
}

// Kinova's published lengths [m] (Jaco 2 DH document, kinova-ros).
constexpr double D1 = 0.2755, D2 = 0.2050, D3 = 0.2050, D4 = 0.2073, D5 = 0.1038, D6 = 0.1038, D7 = 0.1600, e2 = 0.0098;

// j2s7s300: d = [-D1, 0, -(D2+D3), -e2, -(D4+D5), 0, -(D6+D7)], alpha = [pi/2 x 6, pi],
// theta = [-q1, q2, ..., q7], a = 0.
Eigen::Matrix4d jaco7Published(const Eigen::VectorXd& q) {
  const double d[7] = {-D1, 0, -(D2 + D3), -e2, -(D4 + D5), 0, -(D6 + D7)};
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 7; ++i) T = T * dh(i == 0 ? -q[0] : q[i], d[i], 0.0, i == 6 ? M_PI : M_PI / 2);
  return T;
}

// j2n6s300 (60 deg wrist): D2 = 0.41 (upper arm), D3 = 0.2073, D4 = D5 = 0.0741, D6 = 0.16,
// aa = 30 deg; d4 = -(D3 + sin(aa)/sin(2aa) D4), d5 = -(sin(aa)/sin(2aa) (D4 + D5)),
// d6 = -(sin(aa)/sin(2aa) D5 + D6); alpha = [pi/2, pi, pi/2, 2aa, 2aa, pi];
// theta = [-q1, q2 - pi/2, q3 + pi/2, q4, q5 - pi, q6 + pi/2]; a = [0, D2, 0, 0, 0, 0].
Eigen::Matrix4d jaco6Published(const Eigen::VectorXd& q) {
  const double J6_D2 = 0.41, J6_D3 = 0.2073, J6_D4 = 0.0741, J6_D5 = 0.0741, J6_D6 = 0.16, aa = M_PI / 6;
  const double r = std::sin(aa) / std::sin(2 * aa);
  const double d[6] = {D1, 0, -e2, -(J6_D3 + r * J6_D4), -(r * J6_D4 + r * J6_D5), -(r * J6_D5 + J6_D6)};
  const double a[6] = {0, J6_D2, 0, 0, 0, 0};
  const double alpha[6] = {M_PI / 2, M_PI, M_PI / 2, 2 * aa, 2 * aa, M_PI};
  const double theta[6] = {-q[0], q[1] - M_PI / 2, q[2] + M_PI / 2, q[3], q[4] - M_PI, q[5] + M_PI / 2};
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) T = T * dh(theta[i], d[i], a[i], alpha[i]);
  return T;
}
}  // namespace

// FK of the flange against the published product at random configurations; the tool frame
// is the hand centre itself (D7 / D6 are already in the last row).
static void expectMatchesPublished(const char* name, int dof, Eigen::Matrix4d (*published)(const Eigen::VectorXd&)) {
  const RobotModel m = loadRobot(name, configDir());
  ASSERT_EQ(m.dof(), dof);
  probgrasp::Rng rng = probgrasp::makeRng(61, static_cast<std::uint64_t>(dof));
  for (int t = 0; t < 200; ++t) {
    const Eigen::VectorXd q = randomConfiguration(m, rng);
    const Eigen::Matrix4d A = framePose(m, q, m.flangeId()).matrix();
    ASSERT_LT((A - published(q)).cwiseAbs().maxCoeff(), 1e-12) << name;
    ASSERT_LT((framePose(m, q, m.frameId("tool")).matrix() - A).cwiseAbs().maxCoeff(), 1e-15) << name;
  }
}

TEST(Jaco, Jaco7MatchesThePublishedTable) { expectMatchesPublished("jaco7", 7, jaco7Published); }
TEST(Jaco, Jaco6MatchesThePublishedTable) { expectMatchesPublished("jaco6", 6, jaco6Published); }

// Positions derived by hand. Candle, q = (0, pi, 0, pi, 0, pi, 0): every link on joint 1's
// axis, which Kinova's base frame points down (d1 = -D1): the hand centre at
// (0, -e2, -(D1 + D2 + D3 + D4 + D5 + D6 + D7)) = (0, -0.0098, -1.2604). At q = 0 each
// of joints 2, 4, 6 folds its link back: z = -D1 + (D2 + D3) - (D4 + D5) + (D6 + D7) = 0.0872.
TEST(Jaco, Jaco7HandCentreAtCandleAndZero) {
  const RobotModel m = loadRobot("jaco7", configDir());
  Eigen::VectorXd candle(7);
  candle << 0, M_PI, 0, M_PI, 0, M_PI, 0;
  const Eigen::Vector3d c = framePose(m, candle, m.flangeId()).translation();
  EXPECT_NEAR(c.x(), 0.0, 1e-12);
  EXPECT_NEAR(c.y(), -0.0098, 1e-12);
  EXPECT_NEAR(c.z(), -1.2604, 1e-12);
  const Eigen::Vector3d z = framePose(m, Eigen::VectorXd::Zero(7), m.flangeId()).translation();
  EXPECT_NEAR(z.x(), 0.0, 1e-12);
  EXPECT_NEAR(z.y(), -0.0098, 1e-12);
  EXPECT_NEAR(z.z(), 0.0872, 1e-12);
}

// The Jaco has no gripper config: grasp planning must refuse it by name; the Panda has its hand.
TEST(Jaco, NoGripperConfigIsRefusedByName) {
  for (const char* name : {"jaco7", "jaco6"}) {
    const RobotModel m = loadRobot(name, configDir());
    try {
      mountedGripper(m);
      ADD_FAILURE() << name << " has a gripper";
    } catch (const probgrasp::UsageError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(name), std::string::npos) << what;
      EXPECT_NE(what.find("gripper"), std::string::npos) << what;
    }
  }
  EXPECT_EQ(mountedGripper(loadRobot("panda", configDir())), "panda_hand");
}
