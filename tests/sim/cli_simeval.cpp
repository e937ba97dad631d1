// `table --kind reliability` on trial lines: the summary row, the formats, and exit code 1
// (data) when no trial executed a grasp; `sim --out-figure`: one Fig 36 PLY per trial.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli_run.hpp"

namespace {

using probgrasp::test_support::runCli;
using probgrasp::test_support::slurp;
namespace fs = std::filesystem;

std::string writeLines(const std::string& name, const std::string& text) {
  fs::create_directories(PROBGRASP_TEST_TMP);
  const std::string p = (fs::path(PROBGRASP_TEST_TMP) / name).string();
  std::ofstream(p) << text;
  return p;
}

TEST(ReliabilityCli, TableFromTrialLines) {
  // Forecasts 0.9 (success), 0.9 (failure), 0.2 (failure): BS = (0.01 + 0.81 + 0.04) / 3.
  const std::string f =
      writeLines("rel.jsonl",
                 "{\"setup\":\"single\",\"outcome\":\"success\",\"grasp\":{\"p_fc\":0.9,\"score\":0.9}}\n"
                 "{\"setup\":\"single\",\"outcome\":\"failure\",\"grasp\":{\"p_fc\":0.9,\"score\":0.9}}\n"
                 "{\"setup\":\"single\",\"outcome\":\"failure\",\"grasp\":{\"p_fc\":0.2,\"score\":0.2}}\n"
                 "{\"setup\":\"single\",\"outcome\":\"abort\",\"grasp\":null}\n");
  const auto csv = runCli("table " + f + " --kind reliability --format csv");
  ASSERT_EQ(csv.code, 0);
  EXPECT_NE(csv.out.find("single,probabilistic,P_fc,all,3,0.667,0.333,"), std::string::npos) << csv.out;
  EXPECT_NE(csv.out.find(",0.2867,"), std::string::npos) << csv.out;
  EXPECT_NE(runCli("table " + f + " --kind reliability --format latex").out.find("\\end{tabular}"), std::string::npos);
  const std::string none =
      writeLines("rel_none.jsonl", "{\"setup\":\"single\",\"outcome\":\"abort\",\"grasp\":null}\n");
  EXPECT_EQ(runCli("table " + none + " --kind reliability").code, 1);
}

TEST(SimFigureCli, OneFigurePerTrial) {
  const fs::path dir = fs::path(PROBGRASP_TEST_TMP) / "fig36";
  fs::remove_all(dir);
  ASSERT_EQ(runCli("sim --setup single --policy initial-view --trials 2 --seed 9 --no-wall-times --out " +
                   (fs::path(PROBGRASP_TEST_TMP) / "fig36.jsonl").string() + " --out-figure " + dir.string())
                .code,
            0);
  for (int i = 0; i < 2; ++i) {
    const std::string ply = slurp(dir / ("trial_" + std::to_string(i) + ".ply"));
    EXPECT_EQ(ply.rfind("ply\nformat ascii 1.0\n", 0), 0u);
    EXPECT_NE(ply.find("comment path_vertices 6\n"), std::string::npos);  // one policy step: 6 frames
    EXPECT_NE(ply.find("comment frusta 1 "), std::string::npos);
  }
}

}  // namespace
