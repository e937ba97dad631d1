// bag: colour images (rgb8 / bgr8 matched to depth by stamp), the RealSense tf/0 extrinsics
// and joint-angle pose files through a registered resolver. Fixtures written with
// rosbag_storage's own writer.
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <geometry_msgs/Transform.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float32.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/bag.hpp"
#include "probgrasp/io/dataset_spec.hpp"

namespace probgrasp::io {
namespace {
namespace fs = std::filesystem;

fs::path tmpDir() {
  const fs::path d = fs::path(PROBGRASP_TEST_TMP) / "bag_streams";
  fs::create_directories(d);
  return d;
}

constexpr int kW = 8, kH = 6, kCW = 10, kCH = 4;
constexpr double kT0 = 2000.0;

Rgb8 colourAt(int frame, int u, int v) {
  return {static_cast<uint8_t>(10 * frame + u), static_cast<uint8_t>(20 + v), static_cast<uint8_t>(200 - u - v)};
}

geometry_msgs::Transform rosTransform(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  geometry_msgs::Transform m;
  m.translation.x = t.x(), m.translation.y = t.y(), m.translation.z = t.z();
  m.rotation.x = q.x(), m.rotation.y = q.y(), m.rotation.z = q.z(), m.rotation.w = q.w();
  return m;
}

struct StreamOptions {
  std::string colour_encoding = "rgb8";
  double colour_offset_s = 0.004;  ///< colour stamps after depth stamps
  bool tf = true;
  int colour_frames = 4;  ///< colour for the first n of 5 depth frames
};

const Eigen::Vector3d kColourT(0.015, 0.0002, -0.0001);
const Eigen::Quaterniond kColourQ(Eigen::AngleAxisd(0.01, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
const Eigen::Vector3d kDepthT(0.001, 0, 0);

fs::path writeStreamsBag(const std::string& name, const StreamOptions& o) {
  const fs::path path = tmpDir() / name;
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  bag.setCompression(rosbag::compression::LZ4);
  const ros::Time t0(1.0);
  sensor_msgs::CameraInfo ci;
  ci.width = kW, ci.height = kH;
  ci.K = {100, 0, 3.5, 0, 100, 2.5, 0, 0, 1};
  bag.write("/device_0/sensor_0/Depth_0/info/camera_info", t0, ci);
  sensor_msgs::CameraInfo cc;
  cc.width = kCW, cc.height = kCH;
  cc.K = {120, 0, 4.5, 0, 121, 1.5, 0, 0, 1};
  bag.write("/device_0/sensor_1/Color_0/info/camera_info", t0, cc);
  std_msgs::Float32 unit;
  unit.data = 0.001f;
  bag.write("/device_0/sensor_0/option/Depth Units/value", t0, unit);
  if (o.tf) {
    bag.write("/device_0/sensor_0/Depth_0/tf/0", t0, rosTransform(kDepthT, Eigen::Quaterniond::Identity()));
    bag.write("/device_0/sensor_1/Color_0/tf/0", t0, rosTransform(kColourT, kColourQ));
  }
  for (int f = 0; f < 5; ++f) {
    sensor_msgs::Image img;
    img.header.stamp = ros::Time(kT0 + f / 30.0);
    img.width = kW, img.height = kH, img.encoding = "16UC1", img.step = kW * 2;
    img.data.assign(img.step * kH, 0);
    for (size_t i = 0; i < img.data.size(); i += 2) img.data[i] = static_cast<uint8_t>(100 + f);
    bag.write("/device_0/sensor_0/Depth_0/image/data", ros::Time(1.01 + f / 30.0), img);
    if (f < o.colour_frames) {
      sensor_msgs::Image c;
      c.header.stamp = ros::Time(kT0 + f / 30.0 + o.colour_offset_s);
      c.width = kCW, c.height = kCH, c.encoding = o.colour_encoding, c.step = kCW * 3;
      c.data.resize(c.step * kCH);
      for (int v = 0; v < kCH; ++v)
        for (int u = 0; u < kCW; ++u) {
          const Rgb8 px = colourAt(f, u, v);
          uint8_t* p = c.data.data() + v * c.step + 3 * u;
          const bool bgr = o.colour_encoding == "bgr8";
          p[0] = bgr ? px.b : px.r, p[1] = px.g, p[2] = bgr ? px.r : px.b;
        }
      bag.write("/device_0/sensor_1/Color_0/image/data", ros::Time(1.012 + f / 30.0), c);
    }
  }
  bag.close();
  return path;
}

}  // namespace

class ColourEncodings : public ::testing::TestWithParam<const char*> {};

TEST_P(ColourEncodings, ColourAttachedByNearestStamp) {
  StreamOptions o;
  o.colour_encoding = GetParam();
  const auto path = writeStreamsBag(std::string("colour_") + GetParam() + ".bag", o);
  const auto seq = openBagDataset(parseDatasetSpec("bag:" + path.string()));
  ASSERT_EQ(seq->size(), 5u);
  EXPECT_EQ(seq->metadata().extra.at("colour_topic"), "/device_0/sensor_1/Color_0/image/data");
  EXPECT_EQ(seq->metadata().extra.at("frames_with_colour"), "4");
  EXPECT_EQ(seq->metadata().extra.at("colour_intrinsics"), "10x4 fx 120 fy 121 cx 4.5 cy 1.5");
  for (size_t i : {size_t{2}, size_t{0}, size_t{3}}) {
    const DepthFrame f = seq->frame(i);
    ASSERT_TRUE(f.colour.has_value()) << i;
    EXPECT_EQ(f.colour->width(), kCW);
    EXPECT_EQ(f.colour->height(), kCH);
    for (int v = 0; v < kCH; ++v)
      for (int u = 0; u < kCW; ++u)
        EXPECT_EQ((*f.colour)(u, v), colourAt(static_cast<int>(i), u, v)) << i << " " << u << " " << v;
  }
  EXPECT_FALSE(seq->frame(4).colour.has_value());  // no colour message for the last depth frame
}

INSTANTIATE_TEST_SUITE_P(RgbBgr, ColourEncodings, ::testing::Values("rgb8", "bgr8"));

TEST(BagStreams, ColourOutsideTheToleranceOrUnsupportedIsLeftOut) {
  StreamOptions late;
  late.colour_offset_s = 0.02;
  const auto path = writeStreamsBag("colour_late.bag", late);
  // 20 ms late: outside the default 10 ms; with 20 ms every depth frame finds one (frames
  // 1-4 the previous colour image, 13.3 ms before them).
  const auto strict = openBagDataset(parseDatasetSpec("bag:" + path.string()));
  EXPECT_EQ(strict->metadata().extra.at("frames_with_colour"), "0");
  EXPECT_EQ(openBagDataset(parseDatasetSpec("bag:" + path.string() + "?colour_tolerance_s=0.02"))
                ->metadata()
                .extra.at("frames_with_colour"),
            "5");
  EXPECT_FALSE(strict->frame(0).colour.has_value());
  EXPECT_THROW(openBagDataset(parseDatasetSpec("bag:" + path.string() + "?colour_tolerance_s=-1")), UsageError);

  StreamOptions yuv;
  yuv.colour_encoding = "yuv422";
  const auto ypath = writeStreamsBag("colour_yuv.bag", yuv);
  const auto seq = openBagDataset(parseDatasetSpec("bag:" + ypath.string()));
  EXPECT_EQ(seq->size(), 5u);  // depth still usable
  EXPECT_FALSE(seq->frame(0).colour.has_value());
  EXPECT_EQ(seq->metadata().extra.count("colour_topic"), 0u);
}

TEST(BagStreams, DepthToColourExtrinsicsFromTf) {
  const auto path = writeStreamsBag("tf.bag", {});
  const auto seq = openBagDataset(parseDatasetSpec("bag:" + path.string()));
  // Independent: p_colour = R_c^T (R_d p + t_d - t_c) with R_d = I.
  const Eigen::Matrix3d Rc = kColourQ.toRotationMatrix();
  const Eigen::Matrix3d R = Rc.transpose();
  const Eigen::Vector3d t = Rc.transpose() * (kDepthT - kColourT);
  const std::string expect = fmt::format(
      "R [{:.9g} {:.9g} {:.9g}; {:.9g} {:.9g} {:.9g}; {:.9g} {:.9g} {:.9g}] | t [{:.9g} {:.9g} {:.9g}] m (p_colour = T "
      "p_depth)",
      R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2), t.x(), t.y(), t.z());
  EXPECT_EQ(seq->metadata().extra.at("depth_to_colour"), expect);
  EXPECT_NE(seq->metadata().extra.at("colour_tf").find("/device_0/sensor_1/Color_0/tf/0"), std::string::npos);
  StreamOptions none;
  none.tf = false;
  const auto p2 = writeStreamsBag("no_tf.bag", none);
  EXPECT_EQ(openBagDataset(parseDatasetSpec("bag:" + p2.string()))->metadata().extra.count("depth_to_colour"), 0u);
}

TEST(BagStreams, JointAnglePosesThroughTheRegisteredResolver) {
  const auto path = writeStreamsBag("joints.bag", {});
  const fs::path joints = tmpDir() / "joints.csv";
  std::ofstream(joints) << "t,q1,q2,q3\n"
                        << fmt::format("{:.6f} 0.1 0.2 0.3\n{:.6f} 1 2 3  # second\n", kT0 + 0.001, kT0 + 1 / 30.0);
  const std::string spec = "bag:" + path.string() + "?poses=" + joints.string() + "&pose_format=joints&robot=toy";
  setJointPoseResolver({});
  EXPECT_THROW(openBagDataset(parseDatasetSpec(spec)), UsageError);  // none registered
  // A toy "robot": translation (q1, q2, q3) and a rotation q1 about z.
  setJointPoseResolver([](const DatasetSpec& s) {
    EXPECT_EQ(s.get("robot"), "toy");
    return std::function<Transform(const Eigen::VectorXd&, const std::string&)>(
        [](const Eigen::VectorXd& q, const std::string& where) {
          if (q.size() != 3) throwDataError(where, "joints", "expected 3");
          Transform T = Transform::Identity();
          T.linear() = Eigen::AngleAxisd(q[0], Eigen::Vector3d::UnitZ()).toRotationMatrix();
          T.translation() = q;
          return T;
        });
  });
  const auto seq = openBagDataset(parseDatasetSpec(spec));
  ASSERT_EQ(seq->size(), 2u);  // frames 2-4 have no joint row within 20 ms
  EXPECT_EQ(seq->metadata().extra.at("frames_without_pose"), "3");
  EXPECT_EQ(seq->metadata().extra.at("pose_format"), "joints");
  EXPECT_NEAR(seq->frame(1).T_W_C.translation().y(), 2, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(seq->frame(0).T_W_C.linear()).angle(), 0.1, 1e-12);

  // Errors: rows of different length, a 4-joint row for a 3-joint robot, joints without poses.
  std::ofstream(tmpDir() / "ragged.csv") << "1 0.1 0.2 0.3\n2 0.1 0.2\n";
  EXPECT_THROW(readTimedJoints((tmpDir() / "ragged.csv").string()), DataError);
  std::ofstream(tmpDir() / "four.csv") << fmt::format("{:.6f} 0.1 0.2 0.3 0.4\n", kT0);
  EXPECT_THROW(openBagDataset(parseDatasetSpec("bag:" + path.string() + "?poses=" + (tmpDir() / "four.csv").string() +
                                               "&pose_format=joints&robot=toy")),
               DataError);
  EXPECT_THROW(openBagDataset(parseDatasetSpec("bag:" + path.string() + "?pose_format=joints")), UsageError);
  EXPECT_THROW(
      openBagDataset(parseDatasetSpec("bag:" + path.string() + "?poses=" + joints.string() + "&pose_format=dh")),
      UsageError);
  EXPECT_THROW(openBagDataset(parseDatasetSpec("bag:" + path.string() + "?poses=" + joints.string() + "&robot=toy")),
               UsageError);  // robot= without pose_format=joints
  setJointPoseResolver({});
}

TEST(BagStreams, ReadTimedJointsSortsAndNamesLines) {
  std::ofstream(tmpDir() / "j.txt") << "# comment\n3, 0.3, 0.1\n1 0.1 0.2\n\n2 0.2 0.3\n";
  const auto j = readTimedJoints((tmpDir() / "j.txt").string());
  ASSERT_EQ(j.size(), 3u);
  EXPECT_DOUBLE_EQ(j[0].t_s, 1);
  EXPECT_EQ(j[0].line, 3);
  EXPECT_DOUBLE_EQ(j[2].q_rad[0], 0.3);
  std::ofstream(tmpDir() / "bad.txt") << "1 0.1 0.2\n2 0.1 x\n";
  try {
    readTimedJoints((tmpDir() / "bad.txt").string());
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
  std::ofstream(tmpDir() / "one.txt") << "1\n";
  EXPECT_THROW(readTimedJoints((tmpDir() / "one.txt").string()), DataError);
}

}  // namespace probgrasp::io
