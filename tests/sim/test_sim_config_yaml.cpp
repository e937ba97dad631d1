// Sim config files: parsed through loadYamlFile like every other loader, so a key written
// twice (yaml-cpp would silently use the first) and a misspelt key in a section are refused
// with the file, line and field (issue 19 part 3).
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/sim/config.hpp"

namespace {
namespace fs = std::filesystem;

void expectRefused(const std::string& name, const std::string& text, std::initializer_list<std::string> parts) {
  const fs::path tmp = fs::path(PROBGRASP_TEST_TMP) / "sim_config_yaml";
  fs::create_directories(tmp);
  const std::string p = (tmp / name).string();
  std::ofstream(p) << text;
  try {
    probgrasp::sim::loadSimConfig(p);
    ADD_FAILURE() << "accepted " << text;
  } catch (const probgrasp::DataError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    for (const auto& part : parts) EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in " << msg;
  }
}

TEST(SimConfigYaml, DuplicateKeysAreRefused) {
  expectRefused("dup.yaml", "physics:\n  grip_force_n: 20\n  grip_force_n: 70\n",
                {"line 3", "physics.grip_force_n", "duplicate key (first on line 2)"});
}

TEST(SimConfigYaml, MisspeltKeysBelowTheTopLevelAreRefused) {
  expectRefused("typo.yaml", "physics:\n  grip_force: 20\n", {"physics.grip_force", "unknown key"});
  expectRefused("scalar.yaml", "just a string\n", {"expected a map of sections"});
}

TEST(SimConfigYaml, ShippedConfigsLeaveTheApproachToBullet) {
  // bench/sim/RESULTS.md "Approach sweep": the planner's sweep removed every collision-free
  // chips-can grasp (the TSDF band behind the can's rim), Bullet held 4 of 4 without it.
  for (const char* setup : {"single", "clutter"}) {
    const auto c = probgrasp::sim::loadSimConfig(std::string(PROBGRASP_SOURCE_DIR) + "/configs/sim/" + setup + ".yaml");
    EXPECT_FALSE(c.loop.approach_check) << setup;
  }
  probgrasp::sim::SimConfig d;
  EXPECT_TRUE(d.loop.approach_check);  // the library default keeps lib/grasp's sweep
  const fs::path tmp = fs::path(PROBGRASP_TEST_TMP) / "sim_config_yaml";
  fs::create_directories(tmp);
  std::ofstream((tmp / "app.yaml").string()) << "loop:\n  approach_check: true\n";
  EXPECT_TRUE(probgrasp::sim::loadSimConfig((tmp / "app.yaml").string()).loop.approach_check);
  expectRefused("app_bad.yaml", "loop:\n  approach_check: 3\n", {"loop.approach_check"});
}

}  // namespace
