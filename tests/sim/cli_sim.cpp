// `probgrasp sim` and `table --kind sim`: usage errors, same bytes for the same seed and
// for shards, the table.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_run.hpp"

namespace {

using probgrasp::test_support::runCli;
namespace fs = std::filesystem;

std::string tmp(const std::string& name) {
  fs::create_directories(PROBGRASP_TEST_TMP);
  return (fs::path(PROBGRASP_TEST_TMP) / name).string();
}
using probgrasp::test_support::slurp;

TEST(SimCli, UsageErrors) {
  EXPECT_EQ(runCli("sim --setup tabletop --policy circular --trials 1").code, 2);
  EXPECT_EQ(runCli("sim --setup single --policy nope --trials 1").code, 2);
  EXPECT_EQ(runCli("sim --setup single --policy ours-x --trials 1").code, 2);
  EXPECT_EQ(runCli("sim --setup single --policy circular --trials 0").code, 2);
  EXPECT_EQ(runCli("sim --setup single --policy circular --trials 2 --shard 2/2").code, 2);
  EXPECT_EQ(runCli("sim --setup single --policy circular --trials 1 --sim-config /nonexistent.yaml").code, 1);
  // Missing YCB files: a data error (exit 1) naming the object and the file looked for.
  const std::string cfg = tmp("sim_no_ycb.yaml");
  std::ofstream(cfg) << "scene:\n  ycb_root: /nonexistent/ycb\n";
  const auto ycb = runCli("sim --setup single --policy initial-view --trials 1 --sim-config " + cfg, true);
  EXPECT_EQ(ycb.code, 1);
  EXPECT_NE(ycb.out.find("model.urdf"), std::string::npos) << ycb.out;
  const auto r = runCli("sim --setup single --policy nope --trials 1", true);
  EXPECT_NE(r.out.find("--policy"), std::string::npos) << r.out;
}

TEST(SimCli, ShardsConcatenateToOneRunAndTheTableReadsThem) {
  // initial-view: one evaluation per trial, fast.
  const std::string base = "sim --setup single --policy initial-view --trials 2 --seed 9 --no-wall-times";
  const std::string all = tmp("sim_all.jsonl"), s0 = tmp("sim_s0.jsonl"), s1 = tmp("sim_s1.jsonl");
  ASSERT_EQ(runCli(base + " --out " + all).code, 0);
  ASSERT_EQ(runCli(base + " --shard 0/2 --threads 1 --out " + s0).code, 0);
  ASSERT_EQ(runCli(base + " --shard 1/2 --threads 2 --out " + s1).code, 0);
  const std::string a = slurp(all);
  EXPECT_EQ(a, slurp(s0) + slurp(s1));
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 2);
  EXPECT_NE(a.find("\"outcome\""), std::string::npos);
  const auto t = runCli("table " + all + " --kind sim --format csv");
  EXPECT_EQ(t.code, 0);
  EXPECT_NE(t.out.find("\"initial-view\""), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("\"SR\""), std::string::npos);
}

TEST(SimCli, ClutterTrialRuns) {
  // CI's trial of the second setup: four boxes / cylinders, the least visible one the target.
  const std::string out = tmp("sim_clutter.jsonl");
  ASSERT_EQ(runCli("sim --setup clutter --policy initial-view --trials 1 --seed 3 --no-wall-times --out " + out).code,
            0);
  const std::string a = slurp(out);
  EXPECT_NE(a.find("\"setup\":\"clutter\""), std::string::npos) << a;
  EXPECT_NE(a.find("\"last_plan\""), std::string::npos);
  EXPECT_NE(a.find("\"final_p_fc\""), std::string::npos);
}

}  // namespace
