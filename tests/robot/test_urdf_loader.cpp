// loadUrdfModel (urdfdom) against the DH model: a URDF chain whose joint origins are
// written out independently must give the same flange pose as configs/robots/panda.yaml.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "repo_data.hpp"
#include "robot_test_util.hpp"

using namespace probgrasp::robot;
using probgrasp::robot::test::panda;

namespace {
struct UrdfJoint {
  std::string name;
  bool fixed = false;
  double xyz[3] = {0, 0, 0};
  double rpy[3] = {0, 0, 0};
  double axis[3] = {0, 0, 1};
  double lower = 0, upper = 0;
};

// A serial URDF: link0 -joint1-> link1 ... ; a fixed joint after the last revolute one
// ("flange") and an extra fixed joint in the middle to exercise the folding.
std::string writeUrdf(const std::string& name, const std::vector<UrdfJoint>& joints) {
  std::ostringstream os;
  os.precision(17);
  os << "<?xml version=\"1.0\"?>\n<robot name=\"" << name << "\">\n  <link name=\"link0\"/>\n";
  for (size_t i = 0; i < joints.size(); ++i) {
    const UrdfJoint& j = joints[i];
    const std::string parent = i == 0 ? "link0" : "l_" + joints[i - 1].name;
    os << "  <link name=\"l_" << j.name << "\"/>\n";
    os << "  <joint name=\"" << j.name << "\" type=\"" << (j.fixed ? "fixed" : "revolute") << "\">\n";
    os << "    <parent link=\"" << parent << "\"/><child link=\"l_" << j.name << "\"/>\n";
    os << "    <origin xyz=\"" << j.xyz[0] << " " << j.xyz[1] << " " << j.xyz[2] << "\" rpy=\"" << j.rpy[0] << " "
       << j.rpy[1] << " " << j.rpy[2] << "\"/>\n";
    if (!j.fixed) {
      os << "    <axis xyz=\"" << j.axis[0] << " " << j.axis[1] << " " << j.axis[2] << "\"/>\n";
      os << "    <limit lower=\"" << j.lower << "\" upper=\"" << j.upper << "\" effort=\"87\" velocity=\"2.175\"/>\n";
    }
    os << "  </joint>\n";
  }
  os << "</robot>\n";
  const std::string dir = std::string(PROBGRASP_TEST_TMP);
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name + ".urdf";
  std::ofstream(path) << os.str();
  return path;
}

// Joint origins from the modified DH table as URDF would write them: origin of joint i =
// Rx(alpha_{i-1}) then Tx(a_{i-1}), Tz(d_i) -> xyz = (a, -sin(alpha) d, cos(alpha) d),
// rpy = (alpha, 0, 0). Computed here from the table, not from the model's transforms.
std::vector<UrdfJoint> pandaFromDhTable() {
  const double h = M_PI / 2;
  const double a[8] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0};
  const double d[8] = {0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107};
  const double alpha[8] = {0, -h, h, h, -h, h, h, 0};
  std::vector<UrdfJoint> out;
  for (int i = 0; i < 8; ++i) {
    UrdfJoint j;
    j.name = i < 7 ? fmt::format("joint{}", i + 1) : "flange_joint";
    j.fixed = i == 7;
    j.xyz[0] = a[i];
    j.xyz[1] = -std::sin(alpha[i]) * d[i];
    j.xyz[2] = std::cos(alpha[i]) * d[i];
    j.rpy[0] = alpha[i];
    if (i < 7) {
      j.lower = panda().joints[static_cast<size_t>(i)].lower_rad;
      j.upper = panda().joints[static_cast<size_t>(i)].upper_rad;
    }
    out.push_back(j);
  }
  return out;
}

void expectSameFlange(const RobotModel& urdf, int trials, std::uint64_t seed) {
  ASSERT_EQ(urdf.dof(), 7);
  probgrasp::Rng rng = probgrasp::makeRng(seed, 0);
  for (int t = 0; t < trials; ++t) {
    const Eigen::VectorXd q = t == 0 ? Eigen::VectorXd::Zero(7) : randomConfiguration(panda(), rng);
    const Eigen::Isometry3d A = framePose(panda(), q, panda().flangeId());
    const Eigen::Isometry3d B = framePose(urdf, q, urdf.flangeId());
    EXPECT_LT((A.matrix() - B.matrix()).cwiseAbs().maxCoeff(), 1e-12) << "trial " << t;
  }
}
}  // namespace

TEST(UrdfLoader, ChainFromDhTableMatchesDhModelFk) {
  std::vector<UrdfJoint> joints = pandaFromDhTable();
  // A fixed joint between joint 3 and joint 4 (identity split into two halves of joint 4's
  // origin translation) must be folded into joint 4's transform.
  UrdfJoint mid;
  mid.name = "mid_fixed";
  mid.fixed = true;
  mid.xyz[0] = 0.5 * joints[3].xyz[0];
  joints[3].xyz[0] *= 0.5;
  joints.insert(joints.begin() + 3, mid);
  const std::string path = writeUrdf("panda_dh", joints);
  const RobotModel m = loadUrdfModel(path, "link0", "l_flange_joint");
  expectSameFlange(m, 200, 61);
  for (int i = 0; i < 7; ++i) {
    EXPECT_DOUBLE_EQ(m.joints[static_cast<size_t>(i)].lower_rad, panda().joints[static_cast<size_t>(i)].lower_rad);
    EXPECT_DOUBLE_EQ(m.joints[static_cast<size_t>(i)].upper_rad, panda().joints[static_cast<size_t>(i)].upper_rad);
  }
  // q = 0 check pose of the datasets README.
  const Eigen::Vector3d p0 = framePose(m, Eigen::VectorXd::Zero(7), m.flangeId()).translation();
  EXPECT_NEAR((p0 - Eigen::Vector3d(0.088, 0, 0.926)).norm(), 0, 1e-12);
}

// The published franka_description joint origins (robots_fer_kinematics.yaml, the numbers
// the real URDF is generated from) against the DH model.
TEST(UrdfLoader, PublishedFrankaOriginsMatchDhModelFk) {
  const std::string yaml =
      probgrasp::test_support::repoPath("datasets/robots/panda/description/robots_fer_kinematics.yaml").string();
  const YAML::Node k = YAML::LoadFile(yaml);
  std::vector<UrdfJoint> joints;
  for (int i = 1; i <= 8; ++i) {
    const YAML::Node n = k[fmt::format("joint{}", i)]["kinematic"];
    UrdfJoint j;
    j.name = fmt::format("joint{}", i);
    j.fixed = i == 8;  // joint8: flange, fixed
    j.xyz[0] = n["x"].as<double>();
    j.xyz[1] = n["y"].as<double>();
    j.xyz[2] = n["z"].as<double>();
    j.rpy[0] = n["roll"].as<double>();
    j.rpy[1] = n["pitch"].as<double>();
    j.rpy[2] = n["yaw"].as<double>();
    if (i <= 7) {
      j.lower = panda().joints[static_cast<size_t>(i - 1)].lower_rad;
      j.upper = panda().joints[static_cast<size_t>(i - 1)].upper_rad;
    }
    joints.push_back(j);
  }
  const RobotModel m = loadUrdfModel(writeUrdf("panda_fer", joints), "link0", "l_joint8");
  expectSameFlange(m, 200, 62);
}

TEST(UrdfLoader, BadChainsAreDataErrors) {
  const std::string path = writeUrdf("panda_dh_err", pandaFromDhTable());
  EXPECT_THROW(loadUrdfModel(path, "link0", "no_such_link"), probgrasp::DataError);
  EXPECT_THROW(loadUrdfModel(path, "no_such_base", "l_joint3"), probgrasp::DataError);
  EXPECT_THROW(loadUrdfModel(std::string(PROBGRASP_TEST_TMP) + "/missing.urdf", "link0", "l_joint3"), std::exception);
  // A prismatic joint is not supported: clear error naming the joint.
  std::string text;
  {
    std::ifstream f(path);
    text.assign(std::istreambuf_iterator<char>(f), {});
  }
  const auto pos = text.find("name=\"joint2\" type=\"revolute\"");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, std::string("name=\"joint2\" type=\"revolute\"").size(), "name=\"joint2\" type=\"prismatic\"");
  const std::string bad = std::string(PROBGRASP_TEST_TMP) + "/prismatic.urdf";
  std::ofstream(bad) << text;
  try {
    loadUrdfModel(bad, "link0", "l_joint3");
    FAIL() << "prismatic joint accepted";
  } catch (const probgrasp::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("joint2"), std::string::npos) << e.what();
  }
}
