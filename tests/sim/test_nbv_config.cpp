// The next-best-view policies read configs/explore/nbv.yaml (sim::loadNbvConfig): the
// shipped file holds the compiled defaults, a changed file changes the planner, bad keys
// name the file.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/sim/config.hpp"

namespace probgrasp::sim {
namespace {

const std::string kNbvYaml = std::string(PROBGRASP_SOURCE_DIR) + "/configs/explore/nbv.yaml";

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::path(PROBGRASP_TEST_TMP) / "sim_nbv_config";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

TEST(NbvConfig, ShippedFileHoldsTheCompiledDefaults) {
  explore::PlannerParams other;  // every key of the file must be present to restore the defaults
  other.gamma = 0.9;
  other.resolution_factor = 0.5;
  other.step_voxels = 3;
  other.check_all_reachability = !other.check_all_reachability;
  other.candidates.theta_deg = {1};
  other.candidates.phi_count = 3;
  EXPECT_EQ(loadNbvConfig(kNbvYaml, other).toJson(), explore::PlannerParams{}.toJson());
}

TEST(NbvConfig, TheFileIsRead) {
  const std::string path = writeTemp("gamma.yaml", "gamma: 0.2\ncheck_all_reachability: false\ntheta_deg: [20]\n");
  const explore::PlannerParams p = loadNbvConfig(path);
  EXPECT_EQ(p.gamma, 0.2);
  EXPECT_FALSE(p.check_all_reachability);
  EXPECT_EQ(p.candidates.theta_deg, std::vector<double>{20});
  EXPECT_EQ(p.resolution_factor, explore::PlannerParams{}.resolution_factor);  // not in the file: kept
}

TEST(NbvConfig, BadInputNamesTheFile) {
  for (const std::string& text :
       {std::string("gamma_deg: 1\n"), std::string("gamma: 2\n"), std::string("gamma: [1\n")}) {
    const std::string path = writeTemp("bad.yaml", text);
    try {
      loadNbvConfig(path);
      FAIL() << text;
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(loadNbvConfig(kNbvYaml + ".missing"), DataError);
}

}  // namespace
}  // namespace probgrasp::sim
