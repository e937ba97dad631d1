#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/kdl_chain.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "robot_test_util.hpp"

using namespace probgrasp::robot;
using probgrasp::robot::test::configDir;
using probgrasp::robot::test::panda;

TEST(Kinematics, PandaPublishedCheckPoses) {
  const RobotModel& m = panda();
  const int fl = m.flangeId();
  const Eigen::Vector3d p0 = framePose(m, Eigen::VectorXd::Zero(7), fl).translation();
  EXPECT_NEAR(p0.x(), 0.088, 1e-9);
  EXPECT_NEAR(p0.y(), 0.0, 1e-9);
  EXPECT_NEAR(p0.z(), 0.926, 1e-9);
  const Eigen::Vector3d pr = framePose(m, m.ready, fl).translation();
  EXPECT_NEAR(pr.x(), 0.307, 1e-3);
  EXPECT_NEAR(pr.y(), 0.0, 1e-9);
  EXPECT_NEAR(pr.z(), 0.590, 1e-3);
  EXPECT_NEAR(manipulability(jacobian(m, m.ready, fl)), 0.080, 1e-3);
}

TEST(Kinematics, AgreesWithKdlForAllRobots) {
  for (const char* name : {"panda", "jaco7", "jaco6"}) {
    const RobotModel m = loadRobot(name, configDir());
    probgrasp::Rng rng = probgrasp::makeRng(3, 0);
    for (int t = 0; t < 200; ++t) {
      const Eigen::VectorXd q = randomConfiguration(m, rng);
      for (const std::string frame : {"flange", "tool", "camera"}) {
        const int id = m.frameId(frame);
        const Eigen::Isometry3d A = framePose(m, q, id), B = kdlFramePose(m, q, id);
        ASSERT_LT((A.matrix() - B.matrix()).cwiseAbs().maxCoeff(), 1e-12) << name << " " << frame;
      }
    }
  }
}

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  for (const char* name : {"panda", "jaco7", "jaco6"}) {
    const RobotModel m = loadRobot(name, configDir());
    probgrasp::Rng rng = probgrasp::makeRng(5, 0);
    for (int t = 0; t < 20; ++t) {
      const Eigen::VectorXd q = randomConfiguration(m, rng);
      for (const std::string frame : {"flange", "camera", "link4"}) {
        const int id = m.frameId(frame);
        const Eigen::MatrixXd J = jacobian(m, q, id);
        const double h = 1e-6;
        for (int i = 0; i < m.dof(); ++i) {
          Eigen::VectorXd qp = q, qm = q;
          qp[i] += h;
          qm[i] -= h;
          const Eigen::Isometry3d Tp = framePose(m, qp, id), Tm = framePose(m, qm, id);
          const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
          // omega from the skew part of Rdot R^T (eq 75-76)
          const Eigen::Matrix3d W = (Tp.linear() - Tm.linear()) / (2 * h) * framePose(m, q, id).linear().transpose();
          const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
          EXPECT_LT((J.block<3, 1>(0, i) - v).norm(), 1e-7) << name << frame << i;
          EXPECT_LT((J.block<3, 1>(3, i) - w).norm(), 1e-7) << name << frame << i;
        }
      }
    }
  }
}

TEST(Kinematics, ManipulabilityIsInvariantToBaseJointAndZeroAtSingularity) {
  const RobotModel& m = panda();
  Eigen::VectorXd q = m.ready;
  const double m0 = manipulability(jacobian(m, q, m.flangeId()));
  q[0] = 1.3;
  EXPECT_NEAR(manipulability(jacobian(m, q, m.flangeId())), m0, 1e-12);
  // Fully stretched (q = 0 except joint 4 at its limit... use q4 = 0 outside limits to hit the singularity)
  Eigen::VectorXd qs = Eigen::VectorXd::Zero(7);
  EXPECT_LT(manipulability(jacobian(m, qs, m.flangeId())), 1e-9);
}

TEST(Kinematics, JointLimitDistance) {
  const RobotModel& m = panda();
  Eigen::VectorXd q = m.ready;
  // ready: joint 6 at pi/2 (limits -0.0175 .. 3.7525) etc.; the closest is joint 4 (-2.356 to -3.0718 = 0.7156)
  EXPECT_NEAR(jointLimitDistance(m, q), std::min(3.0718 - 2.356194490192345, 2.8973 - M_PI / 4), 1e-12);
  q[3] = -3.2;
  EXPECT_NEAR(jointLimitDistance(m, q), -(3.2 - 3.0718), 1e-12);
}

TEST(RobotModel, BadInputNamesFileAndField) {
  const std::string dir = std::string(PROBGRASP_TEST_TMP);
  std::filesystem::create_directories(dir);
  const std::string p = dir + "/bad_robot.yaml";
  std::ofstream(p)
      << "name: x\ndh_convention: modified\njoints:\n  - {a_m: 0, d_m: 0.3, alpha_rad: 0, theta_offset_rad: 0, "
         "theta_sign: 1, lower_rad: 1, upper_rad: -1, max_velocity_rad_s: 1, max_acceleration_rad_s2: 1}\n";
  try {
    loadRobotModel(p);
    FAIL();
  } catch (const probgrasp::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_robot.yaml: joints[0]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadRobot("nosuchrobot", configDir()), probgrasp::UsageError);
  EXPECT_THROW(panda().frameId("elbow"), probgrasp::UsageError);
}
