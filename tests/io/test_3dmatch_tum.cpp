// The 3DMatch / 7-Scenes and TUM RGB-D flavours of `dir:`, on folders written by the test.
#include <cstdio>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/io/depth_png.hpp"

using namespace probgrasp;
using namespace probgrasp::io;
using probgrasp::test::expectError;
using probgrasp::test::writeText;
namespace fs = std::filesystem;

namespace {

std::string matrixText(const Eigen::Matrix4d& m) {
  std::string s;
  char buf[64];
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof(buf), "%.17g%s", m(r, c), c < 3 ? " " : "\n");
      s += buf;
    }
  }
  return s;
}

Eigen::Matrix4d somePose(double angle, double x) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = Eigen::AngleAxisd(angle, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  m.block<3, 1>(0, 3) = Eigen::Vector3d(x, -0.5, 1.25);
  return m;
}

fs::path make3DMatch(int frames) {
  const fs::path dir = probgrasp::test::scratch() / "seq-01";
  fs::create_directories(dir);
  writeText(dir / "camera-intrinsics.txt", "585 0 4.5\n0 586 3\n0 0 1\n");
  for (int i = 0; i < frames; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof(stem), "frame-%06d", i);
    DepthImage d(10, 7, 0.0f);
    for (int v = 0; v < 7; ++v)
      for (int u = 0; u < 10; ++u) d(u, v) = static_cast<float>((1000 + 7 * u + 11 * v + i) * 1e-3);
    d(4, 4) = 65.535f;  // 7-Scenes' invalid marker, 65535 mm
    writeDepthPng(d, (dir / (std::string(stem) + ".depth.png")).string(), 1e-3);
    writeText(dir / (std::string(stem) + ".pose.txt"), matrixText(somePose(0.1 * i, 0.2 * i)));
  }
  return dir;
}

}  // namespace

TEST(ThreeDMatch, ReadsFramesPosesAndIntrinsics) {
  const fs::path dir = make3DMatch(3);
  auto seq = openDataset("dir:" + dir.string());
  EXPECT_EQ(seq->metadata().kind, "3dmatch");
  ASSERT_EQ(seq->size(), 3u);
  const Intrinsics& k = seq->intrinsics();
  EXPECT_EQ(k.width, 10);  // from the first PNG
  EXPECT_EQ(k.height, 7);
  EXPECT_EQ(k.fx, 585);
  EXPECT_EQ(k.fy, 586);
  EXPECT_EQ(k.cx, 4.5);
  EXPECT_EQ(k.cy, 3);
  EXPECT_DOUBLE_EQ(k.depth_unit_m, 1e-3);
  for (int i = 0; i < 3; ++i) {
    const DepthFrame f = seq->frame(static_cast<size_t>(i));
    EXPECT_LT((f.T_W_C.matrix() - somePose(0.1 * i, 0.2 * i)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_FLOAT_EQ(f.depth(3, 2), static_cast<float>((1000 + 21 + 22 + i) * 1e-3));
    EXPECT_EQ(f.depth(4, 4), 0.0f);  // 65535 is invalid
  }
  auto given = openDataset("dir:" + dir.string() + "?fx=500&fy=501&cx=4.5&cy=3");
  EXPECT_EQ(given->intrinsics().fx, 500);
  EXPECT_EQ(given->intrinsics().cy, 3);
  expectError<UsageError>([&] { openDataset("dir:" + dir.string() + "?fx=500"); }, {"fx, fy, cx, cy"});
  expectError<UsageError>([&] { openDataset("dir:" + dir.string() + "?freiburg=1"); }, {"freiburg"});
}

TEST(ThreeDMatch, BadInput) {
  const fs::path dir = make3DMatch(2);
  const std::string spec = "dir:" + dir.string();
  writeText(dir / "frame-000001.pose.txt", "1 0 0 nan\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  expectError<DataError>([&] { openDataset(spec); }, {"frame-000001.pose.txt", "pose"});
  writeText(dir / "frame-000001.pose.txt", "1 0 0 0\n0 2 0 0\n0 0 1 0\n0 0 0 1\n");
  expectError<DataError>([&] { openDataset(spec); }, {"frame-000001.pose.txt", "pose"});
  writeText(dir / "frame-000001.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  expectError<DataError>([&] { openDataset(spec); }, {"frame-000001.pose.txt", "16 numbers", "12"});
  writeText(dir / "frame-000001.pose.txt", "1 0 0 x\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  expectError<DataError>([&] { openDataset(spec); }, {"frame-000001.pose.txt", "'x'"});
  fs::remove(dir / "frame-000001.pose.txt");
  expectError<DataError>([&] { openDataset(spec); }, {"frame-000001.pose.txt", "not found"});
  writeText(dir / "frame-000001.pose.txt", matrixText(Eigen::Matrix4d::Identity()));
  writeText(dir / "camera-intrinsics.txt", "0 0 320\n0 586 240\n0 0 1\n");
  expectError<DataError>([&] { openDataset(spec); }, {"camera-intrinsics.txt", "fx"});
  writeText(dir / "camera-intrinsics.txt", "585 0 320\n0 -586 240\n0 0 1\n");
  expectError<DataError>([&] { openDataset(spec); }, {"camera-intrinsics.txt", "fy"});
  writeText(dir / "camera-intrinsics.txt", "585 0 320 0 586 240\n");
  expectError<DataError>([&] { openDataset(spec); }, {"camera-intrinsics.txt", "9 numbers"});
  fs::remove(dir / "camera-intrinsics.txt");
  expectError<DataError>([&] { openDataset(spec); }, {"camera-intrinsics.txt", "not found"});
  writeText(dir / "frame-000000.depth.png", "garbage");
  expectError<DataError>([&] { openDataset(spec + "?fx=5&fy=5&cx=4&cy=3"); }, {"frame-000000.depth.png", "decode"});
}

namespace {

fs::path makeTum(const std::string& name) {
  const fs::path dir = probgrasp::test::scratch() / name;
  fs::create_directories(dir / "depth");
  const double stamps[] = {1.0, 1.5, 3.0};
  std::string list = "# depth maps\n# file: 'x.bag'\n# timestamp filename\n";
  for (int i = 0; i < 3; ++i) {
    char file[64];
    std::snprintf(file, sizeof(file), "depth/%.6f.png", stamps[i]);
    DepthImage d(640, 480, static_cast<float>((5000 + 100 * i) / 5000.0));
    d(0, 0) = 0;
    writeDepthPng(d, (dir / file).string(), 1.0 / 5000.0);
    list += std::to_string(stamps[i]) + " " + file + "\n";
  }
  writeText(dir / "depth.txt", list);
  // Poses at 0.99 (matches 1.0), 1.515 (matches 1.5) and 2.0 (3.0 has none within 0.02 s).
  writeText(dir / "groundtruth.txt",
            "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
            "0.99 1 2 3 0 0 0 1\n"
            "1.515 -1 0.5 2 0 0 0.70710678118654752 0.70710678118654752\n"
            "2.0 0 0 0 0.5 0.5 0.5 0.5\n");
  return dir;
}

}  // namespace

TEST(Tum, AssociatesByNearestTimestampAndUsesFreiburgIntrinsics) {
  const fs::path dir = makeTum("rgbd_dataset_freiburg2_test");
  auto seq = openDataset("dir:" + dir.string());
  EXPECT_EQ(seq->metadata().kind, "tum");
  ASSERT_EQ(seq->size(), 2u);
  EXPECT_EQ(seq->metadata().extra.at("dropped_frames"), "1");
  const Intrinsics& k = seq->intrinsics();
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 480);
  EXPECT_DOUBLE_EQ(k.fx, 520.9);  // TUM's published Freiburg 2 calibration
  EXPECT_DOUBLE_EQ(k.fy, 521.0);
  EXPECT_DOUBLE_EQ(k.cx, 325.1);
  EXPECT_DOUBLE_EQ(k.cy, 249.7);
  EXPECT_DOUBLE_EQ(k.depth_unit_m, 1.0 / 5000.0);
  const DepthFrame f0 = seq->frame(0), f1 = seq->frame(1);
  EXPECT_DOUBLE_EQ(f0.timestamp_s, 1.0);
  EXPECT_LT((f0.T_W_C.translation() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_LT((f0.T_W_C.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  // qz = qw = sqrt(1/2): 90 deg about z.
  EXPECT_LT((f1.T_W_C.linear() - Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix()).norm(),
            1e-9);
  EXPECT_FLOAT_EQ(f1.depth(3, 3), static_cast<float>(5100 / 5000.0));
  EXPECT_EQ(f1.depth(0, 0), 0.0f);
  // A wider tolerance picks up the third frame (nearest pose: 2.0).
  auto wide = openDataset("dir:" + dir.string() + "?max_dt_s=1.5");
  ASSERT_EQ(wide->size(), 3u);
  EXPECT_LT((wide->frame(2).T_W_C.linear() - Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5).toRotationMatrix()).norm(), 1e-12);
  auto fr1 = openDataset("dir:" + dir.string() + "?freiburg=1");
  EXPECT_DOUBLE_EQ(fr1->intrinsics().fx, 517.3);
  auto given = openDataset("dir:" + dir.string() + "?fx=525&fy=525&cx=3.5&cy=2.5");
  EXPECT_DOUBLE_EQ(given->intrinsics().cx, 3.5);
}

TEST(Tum, BadInput) {
  const fs::path dir = makeTum("recording");
  const std::string spec = "dir:" + dir.string();
  expectError<UsageError>([&] { openDataset(spec); }, {"freiburg"});
  expectError<UsageError>([&] { openDataset(spec + "?fx=-525&fy=525&cx=3.5&cy=2.5"); }, {"fx"});
  expectError<UsageError>([&] { openDataset(spec + "?freiburg=4"); }, {"freiburg"});
  const std::string ok = spec + "?freiburg=3";
  EXPECT_DOUBLE_EQ(openDataset(ok)->intrinsics().fx, 535.4);
  writeText(dir / "groundtruth.txt", "0.99 1 2 3 0 0 0\n");
  expectError<DataError>([&] { openDataset(ok); }, {"groundtruth.txt", "line 1"});
  writeText(dir / "groundtruth.txt", "0.99 1 2 3 0 0 0 0\n");
  expectError<DataError>([&] { openDataset(ok); }, {"groundtruth.txt", "line 1"});
  writeText(dir / "groundtruth.txt", "0.99 nan 2 3 0 0 0 1\n");
  expectError<DataError>([&] { openDataset(ok); }, {"groundtruth.txt", "line 1"});
  writeText(dir / "groundtruth.txt", "100 1 2 3 0 0 0 1\n");
  expectError<DataError>([&] { openDataset(ok); }, {"depth.txt", "max_dt_s"});
  fs::remove(dir / "groundtruth.txt");
  expectError<DataError>([&] { openDataset(ok + "&format=tum"); }, {"groundtruth.txt", "not found"});
  writeText(dir / "groundtruth.txt", "1.0 1 2 3 0 0 0 1\n");
  writeText(dir / "depth.txt", "1.0\n");
  expectError<DataError>([&] { openDataset(ok); }, {"depth.txt", "line 1"});
}
