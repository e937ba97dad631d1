// Robot YAML files (configs/robots/*.yaml): a misspelt key at any level is refused with the
// file and the dotted field, instead of keeping its default silently (issue 19 part 3).
#include <filesystem>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/robot/robot_model.hpp"

namespace {
namespace fs = std::filesystem;

std::string panda() {
  std::ifstream in(fs::path(PROBGRASP_SOURCE_DIR) / "configs/robots/panda.yaml");
  if (!in) throw std::runtime_error("configs/robots/panda.yaml missing");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// panda.yaml with the first match of `from` replaced by `to`; loaded; the error expected.
void expectUnknownKey(const std::string& from, const std::string& to, const std::string& field) {
  std::string text = panda();
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const fs::path dir = fs::path(PROBGRASP_TEST_TMP) / "robot_keys";
  fs::create_directories(dir);
  const std::string p = (dir / "panda_typo.yaml").string();
  std::ofstream(p) << text;
  try {
    probgrasp::robot::loadRobotModel(p);
    ADD_FAILURE() << "accepted " << to;
  } catch (const probgrasp::DataError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(p + ": " + field + ": unknown key"), std::string::npos) << msg;
  }
}

TEST(RobotConfigKeys, TheShippedFilesLoad) {
  for (const char* name : {"panda", "jaco6", "jaco7"})
    EXPECT_NO_THROW(probgrasp::robot::loadRobot(name, std::string(PROBGRASP_SOURCE_DIR) + "/configs")) << name;
}

TEST(RobotConfigKeys, MisspeltKeysAtEveryLevelAreRefused) {
  expectUnknownKey("capsule_padding_m:", "capsule_paddding_m:", "capsule_paddding_m");
  expectUnknownKey("max_velocity_rad_s:", "max_velocity_rads:", "joints[0].max_velocity_rads");
  expectUnknownKey("flange: {a_m", "flange: {am", "flange.am");
  expectUnknownKey("rpy_rad:", "rpy_deg:", "frames.hand.rpy_deg");
  expectUnknownKey("radius_m: 0.06}", "radius: 0.06}", "capsules[0].radius");
}

}  // namespace
