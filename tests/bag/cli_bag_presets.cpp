// Issue 18 part 6 end to end on a librealsense-layout D435 bag (depth-units topic present):
// `fuse` without poses warns and points to --track icp; the bag gets the d435-handheld
// preset (5 mm voxels, 15 mm truncation, the D435 model and its 0.1-10 m range), and the
// results JSON names the preset and the pixel counts of the depth-range cut.
#include <filesystem>

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float32.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace {
namespace fs = std::filesystem;

/// 32x24 frames at 2.5 m (beyond the old fixed 2 m cut), a quarter of the pixels at 12 m
/// (beyond the D435's 10 m) and a column of no depth.
fs::path d435Bag(const fs::path& dir, int frames) {
  const fs::path path = dir / "d435.bag";
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  sensor_msgs::CameraInfo ci;
  ci.width = 32, ci.height = 24;
  ci.K = {30, 0, 15.5, 0, 30, 11.5, 0, 0, 1};
  bag.write("/device_0/sensor_0/Depth_0/info/camera_info", ros::Time(1.0), ci);
  std_msgs::Float32 unit;
  unit.data = 0.001f;
  bag.write("/device_0/sensor_0/option/Depth Units/value", ros::Time(1.0), unit);
  for (int f = 0; f < frames; ++f) {
    sensor_msgs::Image img;
    img.header.stamp = ros::Time(10.0 + f / 30.0);
    img.width = 32, img.height = 24, img.encoding = "16UC1", img.step = 64;
    img.data.assign(32 * 24 * 2, 0);
    for (int v = 0; v < 24; ++v)
      for (int u = 1; u < 32; ++u) {  // column 0: no depth
        const int mm = (u % 4 == 0) ? 12000 : 2500;
        img.data[2 * (v * 32 + u)] = static_cast<uint8_t>(mm & 0xff);
        img.data[2 * (v * 32 + u) + 1] = static_cast<uint8_t>(mm >> 8);
      }
    bag.write("/device_0/sensor_0/Depth_0/image/data", ros::Time(1.1 + f), img);
  }
  bag.close();
  return path;
}

}  // namespace

TEST(BagCli, D435BagWithoutPosesWarnsAndGetsTheHandheldPreset) {
  const fs::path dir = probgrasp::test_support::makeScratchDir("bag_presets");
  const fs::path bag = d435Bag(dir, 2);
  const fs::path out = dir / "fuse.json";
  const auto r = probgrasp::test_support::runCli("fuse 'bag:" + bag.string() + "' --variant bylow-const --out-volume " +
                                                     (dir / "v.pgv").string() + " --out " + out.string(),
                                                 true);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("no camera poses"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--track icp"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(probgrasp::test_support::slurp(out));
  EXPECT_EQ(j.at("preset").at("name"), "d435-handheld");
  EXPECT_NE(j.at("preset").at("source").get<std::string>().find("sensor d435"), std::string::npos);
  EXPECT_EQ(j.at("poses_given"), false);
  const auto& p = j.at("parameters");
  EXPECT_EQ(p.at("voxel_size_m").get<double>(), 0.005);
  EXPECT_EQ(p.at("truncation_m").get<double>(), 0.015);
  EXPECT_EQ(p.at("sensor"), "d435");
  EXPECT_EQ(p.at("max_depth_m").get<double>(), 10.0);  // the sensor's, not the old 2 m
  EXPECT_EQ(p.at("limit_sources").at("max_depth_m"), "sensor d435");
  // Per frame: 24 px without depth, 7 x 24 at 12 m cut, the rest (24 x 24) at 2.5 m kept.
  const auto& c = j.at("pixel_counts");
  EXPECT_EQ(c.at("total").get<int>(), 2 * 32 * 24);
  EXPECT_EQ(c.at("no_depth").get<int>(), 2 * 24);
  EXPECT_EQ(c.at("rejected").at("beyond_max_depth").get<int>(), 2 * 7 * 24);
  EXPECT_EQ(c.at("used").get<int>(), 2 * 24 * 24);

  // --depth-range overrides the sensor; bad ranges are usage errors; --preset robi wins over the bag's.
  const std::string base = "fuse 'bag:" + bag.string() + "' --variant bylow-const --out-volume " +
                           (dir / "w.pgv").string() + " --out " + (dir / "w.json").string();
  // (--voxel-size: the robi preset's 0.5 mm would make a 2.7 m wide frame a GB volume.)
  const auto ranged =
      probgrasp::test_support::runCli(base + " --depth-range 0.5,20 --preset robi --voxel-size 0.02", true);
  ASSERT_EQ(ranged.code, 0) << ranged.out;
  const nlohmann::json w = nlohmann::json::parse(probgrasp::test_support::slurp(dir / "w.json"));
  EXPECT_EQ(w.at("preset").at("name"), "robi");
  EXPECT_EQ(w.at("preset").at("source"), "--preset");
  EXPECT_EQ(w.at("parameters").at("truncation_m").get<double>(), 0.0015);  // robi's (Table 3)
  EXPECT_EQ(w.at("parameters").at("limit_sources").at("max_depth_m"), "--depth-range");
  EXPECT_EQ(w.at("pixel_counts").at("rejected").at("beyond_max_depth").get<int>(), 0);
  for (const char* bad : {"2,1", "1,1", "-0.1,2", "0.1,inf", "0.1", "a,b"}) {
    const auto e = probgrasp::test_support::runCli(base + " --depth-range " + bad, true);
    EXPECT_EQ(e.code, 2) << bad << ": " << e.out;
    EXPECT_NE(e.out.find("--depth-range"), std::string::npos) << e.out;
  }
}
