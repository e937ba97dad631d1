// bag: datasets. Fixtures are written here with rosbag_storage's writer (plain, LZ4, BZ2).
#include <filesystem>
#include <fstream>

#include <cstring>

#include <fmt/format.h>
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
  const fs::path d = fs::path(PROBGRASP_TEST_TMP) / "bag";
  fs::create_directories(d);
  return d;
}

constexpr int kW = 8, kH = 6;
constexpr double kT0 = 1000.0;  // header stamp of frame 0 [s]; frames 1/30 s apart

uint16_t countAt(int frame, int u, int v) { return static_cast<uint16_t>(500 + 100 * frame + 10 * v + u); }

struct FixtureOptions {
  uint32_t compression = rosbag::compression::Uncompressed;
  bool realsense = true;
  float depth_unit = 0.0005f;
  int frames = 5;
  std::string encoding = "16UC1";
};

// A RealSense-layout (or plain ROS) bag with `frames` depth images.
fs::path writeBag(const std::string& name, const FixtureOptions& o) {
  const fs::path path = tmpDir() / name;
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  bag.setCompression(static_cast<rosbag::compression::CompressionType>(o.compression));
  const std::string depth = o.realsense ? "/device_0/sensor_0/Depth_0/image/data" : "/camera/depth/image_raw";
  const std::string info = o.realsense ? "/device_0/sensor_0/Depth_0/info/camera_info" : "/camera/depth/camera_info";
  const ros::Time t0(1.0);
  sensor_msgs::CameraInfo ci;
  ci.width = kW, ci.height = kH;
  ci.K = {100.5, 0, 3.25, 0, 101.5, 2.75, 0, 0, 1};
  bag.write(info, t0, ci);
  if (o.realsense) {
    std_msgs::Float32 unit;
    unit.data = o.depth_unit;
    bag.write("/device_0/sensor_0/option/Depth Units/value", t0, unit);
  }
  for (int f = 0; f < o.frames; ++f) {
    sensor_msgs::Image img;
    img.header.stamp = ros::Time(kT0 + f / 30.0);
    img.width = kW, img.height = kH;
    img.encoding = o.encoding;
    img.is_bigendian = 0;
    const bool f32 = o.encoding == "32FC1";
    img.step = kW * (f32 ? 4 : 2);
    img.data.resize(img.step * kH);
    for (int v = 0; v < kH; ++v)
      for (int u = 0; u < kW; ++u) {
        uint8_t* p = img.data.data() + v * img.step + u * (f32 ? 4 : 2);
        if (f32) {
          const float z = static_cast<float>(countAt(f, u, v) * 0.001);
          std::memcpy(p, &z, 4);
        } else {
          const uint16_t c = countAt(f, u, v);
          std::memcpy(p, &c, 2);
        }
      }
    bag.write(depth, ros::Time(1.0 + 0.01 + f / 30.0), img);
  }
  bag.close();
  return path;
}

fs::path writePoses(const std::string& name, const std::string& text) {
  const fs::path p = tmpDir() / name;
  std::ofstream(p) << text;
  return p;
}

class Compressions : public ::testing::TestWithParam<uint32_t> {};

TEST_P(Compressions, RealSenseLayoutReadsBack) {
  registerBagDatasetKind();
  FixtureOptions o;
  o.compression = GetParam();
  const auto path = writeBag("rs_" + std::to_string(GetParam()) + ".bag", o);
  const auto seq = openDataset("bag:" + path.string());
  ASSERT_EQ(seq->size(), 5u);
  const auto& k = seq->intrinsics();
  EXPECT_EQ(k.width, kW);
  EXPECT_EQ(k.height, kH);
  EXPECT_DOUBLE_EQ(k.fx, 100.5);
  EXPECT_DOUBLE_EQ(k.fy, 101.5);
  EXPECT_DOUBLE_EQ(k.cx, 3.25);
  EXPECT_DOUBLE_EQ(k.cy, 2.75);
  EXPECT_DOUBLE_EQ(k.depth_unit_m, 0.0005);             // Float32 on the Depth Units topic, read as its decimal
  for (size_t i : {size_t{3}, size_t{0}, size_t{4}}) {  // random access
    const auto f = seq->frame(i);
    EXPECT_NEAR(f.timestamp_s, kT0 + static_cast<double>(i) / 30.0, 1e-6);
    EXPECT_FLOAT_EQ(f.depth(2, 3), static_cast<float>(countAt(static_cast<int>(i), 2, 3) * 0.0005));
    EXPECT_TRUE(f.T_W_C.isApprox(Transform::Identity()));
  }
  EXPECT_EQ(seq->metadata().kind, "bag");
  EXPECT_EQ(seq->metadata().extra.at("depth_messages"), "5");
}

INSTANTIATE_TEST_SUITE_P(PlainLz4Bz2, Compressions,
                         ::testing::Values(rosbag::compression::Uncompressed, rosbag::compression::LZ4,
                                           rosbag::compression::BZ2));

TEST(Bag, PlainRosTopicsAndFloatDepth) {
  FixtureOptions o;
  o.realsense = false;
  o.encoding = "32FC1";
  const auto path = writeBag("plain.bag", o);
  EXPECT_THROW(openBagDataset(parseDatasetSpec("bag:" + path.string())), DataError);  // no RealSense topic
  const auto seq = openBagDataset(parseDatasetSpec(
      "bag:" + path.string() + "?depth_topic=/camera/depth/image_raw&info_topic=/camera/depth/camera_info"));
  ASSERT_EQ(seq->size(), 5u);
  EXPECT_NEAR(seq->frame(1).depth(4, 5), countAt(1, 4, 5) * 0.001, 1e-6);
  EXPECT_THROW(openBagDataset(parseDatasetSpec("bag:" + path.string() + "?depth_topic=/camera/depth/image_raw")),
               UsageError);
  EXPECT_THROW(openBagDataset(parseDatasetSpec("bag:" + path.string() +
                                               "?depth_topic=/nope&info_topic=/camera/depth/camera_info")),
               DataError);
  EXPECT_THROW(openBagDataset(parseDatasetSpec("bag:" + path.string() + "?depht_topic=/x")), UsageError);  // typo
}

TEST(Bag, PosesMatchedByNearestStampWithinTolerance) {
  const auto path = writeBag("posed.bag", {});
  // Poses for frames 0, 1, 3 (a few ms off); frame 2 has none within 20 ms, frame 4 is
  // covered by a 4x4 line. Times not sorted in the file.
  const std::string t = fmt::format(
      "t,x,y,z,qx,qy,qz,qw\n"
      "{:.6f} 1 0 0 0 0 0 1\n"
      "{:.6f} 0 2 0 0 0 0.7071067811865476 0.7071067811865476\n"
      "{:.6f} 0 0 1 0 0 0 1\n"
      "{:.6f} 0 0 3 0 0 0 1\n"
      "{:.6f}, 1,0,0,0.5, 0,1,0,0, 0,0,1,0, 0,0,0,1\n",
      kT0 + 1 / 30.0 + 0.004, kT0 - 0.003, kT0 + 3 / 30.0, kT0 + 2 / 30.0 + 0.025, kT0 + 4 / 30.0);
  const auto poses = writePoses("poses.csv", t);
  const auto seq = openBagDataset(parseDatasetSpec("bag:" + path.string() + "?poses=" + poses.string()));
  ASSERT_EQ(seq->size(), 4u);  // frame 2 skipped
  EXPECT_EQ(seq->metadata().extra.at("frames_without_pose"), "1");
  EXPECT_NEAR(seq->frame(0).T_W_C.translation().y(), 2, 1e-12);
  EXPECT_NEAR(seq->frame(0).T_W_C.translation().x(), 0, 1e-12);
  EXPECT_NEAR(seq->frame(1).T_W_C.translation().x(), 1, 1e-12);
  EXPECT_NEAR(seq->frame(2).timestamp_s, kT0 + 3 / 30.0, 1e-6);
  EXPECT_NEAR(seq->frame(2).T_W_C.translation().z(), 1, 1e-12);
  EXPECT_NEAR(seq->frame(3).T_W_C.translation().x(), 0.5, 1e-12);
  // A wider tolerance takes frame 2's pose 25 ms away.
  EXPECT_EQ(openBagDataset(parseDatasetSpec("bag:" + path.string() + "?pose_tolerance_s=0.03&poses=" + poses.string()))
                ->size(),
            5u);
}

TEST(Bag, NearestPoseBruteForce) {
  std::vector<TimedPose> poses;
  for (double t : {0.0, 0.1, 0.25, 0.26, 1.0}) poses.push_back({t, Transform::Identity()});
  for (double q = -0.2; q < 1.3; q += 0.013) {
    long best = -1;
    double bd = 0.05;
    for (size_t i = 0; i < poses.size(); ++i)
      if (std::abs(poses[i].t_s - q) < bd) bd = std::abs(poses[i].t_s - q), best = static_cast<long>(i);
    const long got = nearestPose(poses, q, 0.05);
    if (best < 0) {
      EXPECT_EQ(got, -1) << q;
    } else {
      ASSERT_GE(got, 0) << q;
      EXPECT_NEAR(std::abs(poses[static_cast<size_t>(got)].t_s - q), bd, 1e-15) << q;
    }
  }
}

TEST(Bag, BadPoseFilesAreDataErrors) {
  for (const auto& [name, text] :
       std::vector<std::pair<std::string, std::string>>{{"short.csv", "1 2 3\n"},
                                                        {"zeroq.csv", "1 0 0 0 0 0 0 0\n"},
                                                        {"empty.csv", "# nothing\n"},
                                                        {"text.csv", "1 0 0 0 0 0 0 1\nfoo bar\n"}}) {
    try {
      readTimedPoses(writePoses(name, text).string());
      ADD_FAILURE() << name;
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(Bag, CorruptAndTruncatedBagsAreDataErrors) {
  const auto good = writeBag("good.bag", {});
  const auto size = fs::file_size(good);
  const fs::path truncated = tmpDir() / "truncated.bag";
  {
    std::ifstream in(good, std::ios::binary);
    std::string bytes(size / 2, '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::ofstream(truncated, std::ios::binary) << bytes;
  }
  const fs::path garbage = tmpDir() / "garbage.bag";
  std::ofstream(garbage, std::ios::binary) << "#ROSBAG V2.0\nthis is not a bag at all";
  const fs::path text = tmpDir() / "text.bag";
  std::ofstream(text) << "hello\n";
  for (const auto& p : {truncated, garbage, text, tmpDir() / "missing.bag"}) {
    try {
      openBagDataset(parseDatasetSpec("bag:" + p.string()));
      ADD_FAILURE() << p << " opened";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(p.filename().string()), std::string::npos) << e.what();
      // A missing file is named as missing, not as a broken bag.
      const bool missing = p.filename() == "missing.bag";
      EXPECT_EQ(std::string(e.what()).find("does not exist") != std::string::npos, missing) << e.what();
    }
  }
}

TEST(Bag, ListsTopicsWithCounts) {
  const auto path = writeBag("topics.bag", {});
  const auto topics = listBagTopics(path.string());
  ASSERT_EQ(topics.size(), 3u);
  for (const auto& t : topics)
    if (t.topic == "/device_0/sensor_0/Depth_0/image/data") {
      EXPECT_EQ(t.datatype, "sensor_msgs/Image");
      EXPECT_EQ(t.messages, 5u);
    }
}

}  // namespace
}  // namespace probgrasp::io
