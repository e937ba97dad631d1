// Each class of bad ROBI input gets an error that names the file and the field.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io_test_util.hpp"
#include "probgrasp/io/dataset_spec.hpp"

using namespace probgrasp;
using namespace probgrasp::io;
using probgrasp::test::expectError;
using probgrasp::test::writeText;
namespace fs = std::filesystem;

class RobiBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    root = probgrasp::test::copyFixture();
    scene = root / "Tiny" / "Scene_1";
    depth = scene / "Ensenso" / "Depth";
    spec = "robi:" + scene.string();
  }
  fs::path root, scene, depth;
  std::string spec;
};

TEST_F(RobiBadInput, MissingFilesAndFolders) {
  expectError<DataError>([&] { openDataset("robi:" + (root / "Tiny" / "Scene_9").string()); },
                         {"Scene_9", "not found"});
  fs::remove(scene / "Ensenso" / "list.txt");
  expectError<DataError>([&] { openDataset(spec); }, {"list.txt", "not found"});
  writeText(scene / "Ensenso" / "list.txt", "view_71\nview_99\n");
  expectError<DataError>([&] { openDataset(spec); }, {"DEPTH_view_99.json", "not found"});
  writeText(scene / "Ensenso" / "list.txt", "view_71\nthe second view\n");
  expectError<DataError>([&] { openDataset(spec); }, {"list.txt", "line 2", "the second view"});
  writeText(scene / "Ensenso" / "list.txt", "view_71\n");
  fs::remove(depth / "DEPTH_view_71.png");
  auto seq = openDataset(spec);  // pixels are read lazily
  expectError<DataError>([&] { seq->frame(0); }, {"DEPTH_view_71.png", "not found"});
  fs::remove_all(scene / "GT_Depth_Raw");
  expectError<DataError>([&] { openDataset(spec + "?gt=1"); }, {"GT_Depth_Raw", "not found"});
}

TEST_F(RobiBadInput, MissingCameraFileListsWhereItLooked) {
  fs::remove_all(root / "cam");
  expectError<DataError>([&] { openDataset(spec); },
                         {"Ensenso_DEPTH.yml", (scene / "cam").string(), (root / "cam").string(), "?cam="});
  expectError<DataError>([&] { openDataset(spec + "?cam=" + (root / "nope.yml").string()); },
                         {"nope.yml", "not found"});
}

TEST_F(RobiBadInput, CorruptPngWrongDepthChannelsAndSize) {
  writeText(depth / "DEPTH_view_72.png", "not a png");
  cv::imwrite((depth / "DEPTH_view_73.png").string(), cv::Mat(6, 8, CV_8UC1, cv::Scalar(3)));
  auto seq = openDataset(spec);
  EXPECT_NO_THROW(seq->frame(0));
  expectError<DataError>([&] { seq->frame(1); }, {"DEPTH_view_72.png", "decode"});
  expectError<DataError>([&] { seq->frame(2); }, {"DEPTH_view_73.png", "8-bit"});
  cv::imwrite((depth / "DEPTH_view_73.png").string(), cv::Mat(6, 8, CV_16UC3, cv::Scalar(3, 3, 3)));
  expectError<DataError>([&] { seq->frame(2); }, {"DEPTH_view_73.png", "channels"});
  cv::imwrite((depth / "DEPTH_view_73.png").string(), cv::Mat(5, 8, CV_16UC1, cv::Scalar(3)));
  expectError<DataError>([&] { seq->frame(2); }, {"DEPTH_view_73.png", "size", "8x5", "8x6"});
}

TEST_F(RobiBadInput, CorruptJson) {
  writeText(depth / "DEPTH_view_72.json", "{\"cam_pose\": [1, 0, 0,");
  expectError<DataError>([&] { openDataset(spec); }, {"DEPTH_view_72.json", "invalid JSON"});
  writeText(depth / "DEPTH_view_72.json", "{\"pose\": []}");
  expectError<DataError>([&] { openDataset(spec); }, {"DEPTH_view_72.json", "cam_pose", "missing"});
  writeText(depth / "DEPTH_view_72.json", "{\"cam_pose\": [1, 0, 0]}");
  expectError<DataError>([&] { openDataset(spec); }, {"DEPTH_view_72.json", "cam_pose"});
  writeText(depth / "DEPTH_view_72.json", "{\"cam_pose\": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}");
  writeText(scene / "GT_world2obj.json", "{\"Object_1\": ");
  expectError<DataError>([&] { openDataset(spec); }, {"GT_world2obj.json", "invalid JSON"});
}

TEST_F(RobiBadInput, NonFiniteAndNonOrthonormalPoses) {
  // A rotation scaled by 1.1 (not orthonormal).
  writeText(depth / "DEPTH_view_72.json", "{\"cam_pose\": [[1.1,0,0,0],[0,1.1,0,0],[0,0,1.1,500],[0,0,0,1]]}");
  expectError<DataError>([&] { openDataset(spec); }, {"DEPTH_view_72.json", "cam_pose"});
  // A reflection (det -1).
  writeText(depth / "DEPTH_view_72.json", "{\"cam_pose\": [[1,0,0,0],[0,1,0,0],[0,0,-1,500],[0,0,0,1]]}");
  expectError<DataError>([&] { openDataset(spec); }, {"DEPTH_view_72.json", "cam_pose"});
  // JSON has no NaN literal; an overflowing number is the way a non-finite value gets in.
  writeText(depth / "DEPTH_view_72.json", "{\"cam_pose\": [[1,0,0,1e999],[0,1,0,0],[0,0,1,500],[0,0,0,1]]}");
  expectError<DataError>([&] { openDataset(spec); }, {"DEPTH_view_72.json"});
  writeText(depth / "DEPTH_view_72.json", "{\"cam_pose\": [[1,0,0,null],[0,1,0,0],[0,0,1,500],[0,0,0,1]]}");
  expectError<DataError>([&] { openDataset(spec); }, {"DEPTH_view_72.json", "cam_pose"});
  writeText(depth / "DEPTH_view_72.json", "{\"cam_pose\": [[1,0,0,0],[0,1,0,0],[0,0,1,500],[0,0,0,1]]}");
  writeText(scene / "GT_world2obj.json", "{\"Object_1\": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}");
  expectError<DataError>([&] { openDataset(spec); }, {"GT_world2obj.json", "Object_1"});
}

TEST_F(RobiBadInput, CorruptYamlAndBadIntrinsics) {
  const fs::path cam = root / "cam" / "Ensenso_DEPTH.yml";
  writeText(cam, "depth_unit: 0.03125\nwidth: [8\nheight: 6\n");
  expectError<DataError>([&] { openDataset(spec); }, {"Ensenso_DEPTH.yml", "invalid YAML"});
  writeText(cam, "depth_unit: 0.03125\nwidth: 8\nheight: 6\nfx: 0\nfy: 10\ncx: 3.5\ncy: 2.5\n");
  expectError<DataError>([&] { openDataset(spec); }, {"Ensenso_DEPTH.yml", "fx"});
  writeText(cam, "depth_unit: 0.03125\nwidth: 8\nheight: 6\nfx: 10\nfy: -10\ncx: 3.5\ncy: 2.5\n");
  expectError<DataError>([&] { openDataset(spec); }, {"Ensenso_DEPTH.yml", "fy"});
  writeText(cam, "depth_unit: -1\nwidth: 8\nheight: 6\nfx: 10\nfy: 10\ncx: 3.5\ncy: 2.5\n");
  expectError<DataError>([&] { openDataset(spec); }, {"Ensenso_DEPTH.yml", "depth_unit"});
  writeText(cam, "depth_unit: 0.03125\nwidth: 8\nheight: 0\nfx: 10\nfy: 10\ncx: 3.5\ncy: 2.5\n");
  expectError<DataError>([&] { openDataset(spec); }, {"Ensenso_DEPTH.yml", "height"});
  writeText(cam, "depth_unit: 0.03125\nwidth: 8\nheight: 6\nfy: 10\ncx: 3.5\ncy: 2.5\n");
  expectError<DataError>([&] { openDataset(spec); }, {"Ensenso_DEPTH.yml", "fx", "missing"});
  writeText(cam, "depth_unit: 0.03125\nwidth: 8\nheight: 6\nfx: ten\nfy: 10\ncx: 3.5\ncy: 2.5\n");
  expectError<DataError>([&] { openDataset(spec); }, {"Ensenso_DEPTH.yml", "fx", "not a number"});
}

TEST_F(RobiBadInput, UnknownParametersAndValues) {
  expectError<UsageError>([&] { openDataset(spec + "?sensr=Ensenso"); }, {"sensr", "sensor"});
  expectError<UsageError>([&] { openDataset(spec + "?gt=perhaps"); }, {"gt", "perhaps"});
  expectError<UsageError>([&] { openDataset(spec + "?model_unit=inch"); }, {"model_unit", "inch"});
  expectError<DataError>([&] { openDataset(spec + "?sensor=Kinect"); }, {"Kinect"});
}
