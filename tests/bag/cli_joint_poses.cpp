// `probgrasp dataset info bag:...?poses=J&pose_format=joints&robot=panda&handeye=X.yaml`: the
// CLI's joint-angle resolver (tools/probgrasp/dataset_kinds.cpp). The camera pose must be
// the base-to-flange forward kinematics times the hand-eye T_E_C (thesis eq 15), checked
// on a one-frame bag through `dataset info`'s pose bounds (min = max = the camera centre).

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace {
namespace fs = std::filesystem;

using probgrasp::test_support::CliRun;
CliRun run(const std::string& args) { return probgrasp::test_support::runCli(args, false); }

fs::path dir() {
  const fs::path d = fs::path(PROBGRASP_TEST_TMP) / "bag_cli";
  fs::create_directories(d);
  return d;
}

constexpr double kStamp = 500.25;

fs::path oneFrameBag(const std::string& name = "one.bag") {
  const fs::path path = dir() / name;
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  sensor_msgs::CameraInfo ci;
  ci.width = 4, ci.height = 3;
  ci.K = {50, 0, 1.5, 0, 50, 1, 0, 0, 1};
  bag.write("/device_0/sensor_0/Depth_0/info/camera_info", ros::Time(1.0), ci);
  sensor_msgs::Image img;
  img.header.stamp = ros::Time(kStamp);
  img.width = 4, img.height = 3, img.encoding = "16UC1", img.step = 8;
  img.data.assign(24, 0);
  img.data[0] = 200;
  bag.write("/device_0/sensor_0/Depth_0/image/data", ros::Time(1.1), img);
  bag.close();
  return path;
}

std::string handEyeYaml(const Eigen::Isometry3d& X, const std::string& parent) {
  std::string s = "parent: " + parent + "\nchild: camera\nmatrix:\n";
  for (int i = 0; i < 4; ++i)
    s += fmt::format("  - [{:.17g}, {:.17g}, {:.17g}, {:.17g}]\n", X(i, 0), X(i, 1), X(i, 2), X(i, 3));
  return s;
}

}  // namespace

TEST(BagCli, JointAnglesBecomeFlangePoseTimesHandEye) {
  const fs::path bag = oneFrameBag();
  Eigen::VectorXd q(7);
  q << 0.1, -0.6, 0.2, -2.0, 0.15, 1.7, 0.6;
  std::ofstream(dir() / "joints.csv") << "t,q1,q2,q3,q4,q5,q6,q7\n"
                                      << fmt::format("{:.6f}", kStamp + 0.003) << " 0.1 -0.6 0.2 -2.0 0.15 1.7 0.6\n";
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, -1, 0.4).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.05, -0.03, 0.06);
  std::ofstream(dir() / "X.yaml") << handEyeYaml(X, "flange");
  std::ofstream(dir() / "X_base.yaml") << handEyeYaml(X, "base");

  const std::string base =
      "bag:" + bag.string() + "?poses=" + (dir() / "joints.csv").string() + "&pose_format=joints&robot=panda";
  const CliRun r = run("dataset info '" + base + "&handeye=" + (dir() / "X.yaml").string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto model = probgrasp::robot::loadRobot("panda", std::string(PROBGRASP_SOURCE_DIR) + "/configs");
  const Eigen::Vector3d c = (probgrasp::robot::framePose(model, q, model.flangeId()) * X).translation();
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(j.at("pose_bounds").at("min")[a].get<double>(), c[a], 1e-9) << a;
    EXPECT_NEAR(j.at("pose_bounds").at("max")[a].get<double>(), c[a], 1e-9) << a;
  }
  // The order matters: X * FK would put the camera elsewhere.
  const Eigen::Vector3d wrong = (X * probgrasp::robot::framePose(model, q, model.flangeId())).translation();
  EXPECT_GT((wrong - c).norm(), 0.01);

  EXPECT_EQ(run("dataset info '" + base + "&handeye=" + (dir() / "X_base.yaml").string() + "'").code,
            1);                                           // eye-to-hand
  EXPECT_EQ(run("dataset info '" + base + "'").code, 2);  // no handeye
  EXPECT_EQ(run("dataset info '" + base + "&handeye=" + (dir() / "nope.yaml").string() + "'").code, 1);
}

// A pose file on another clock (no pose within the tolerance of any depth frame) is a data
// error naming the bag and the pose file (issue 19: it was reported as an empty --frames).
TEST(BagCli, PosesThatNeverMatchAreNamedAsSuch) {
  const fs::path bag = oneFrameBag("poses_far.bag");
  const fs::path poses = dir() / "far_poses.txt";
  std::ofstream(poses) << "9000.0 0 0 0 0 0 0 1\n9001.0 0 0 0 0 0 0 1\n";
  const CliRun r = probgrasp::test_support::runCli(
      "fuse 'bag:" + bag.string() + "?poses=" + poses.string() + "' --out-volume " + (dir() / "far.pgv").string(),
      true);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(bag.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(poses.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("none of the 1 depth frames"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("--frames"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir() / "far.pgv"));
}
