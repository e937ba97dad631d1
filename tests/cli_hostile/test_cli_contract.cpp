// The CLI contract items of issue 15 that a hostile row cannot show: `montecarlo
// --out-config` -> `fuse --config` round trip, fuse without --out-cloud, the cloud's sigma
// in metres, the deprecated prior key, integer counts in JSON, the --ik-budget alias.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "../common/cli_run.hpp"
#include "probgrasp/fusion/surface_io.hpp"

namespace fs = std::filesystem;
using probgrasp::test_support::CliRun;
using probgrasp::test_support::runCli;
using probgrasp::test_support::slurp;

namespace {

const std::string kRobi = "'robi:" + std::string(PROBGRASP_SOURCE_DIR) + "/datasets/fixtures/robi_tiny/Tiny/Scene_1'";

fs::path scratch() {
  static const fs::path d = probgrasp::test_support::makeScratchDir("cli_contract");
  return d;
}

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

/// A small montecarlo grid (3 x 3 cells, 50 trials) so the test runs in well under a second.
fs::path smallGridConfig() {
  const fs::path p = scratch() / "mc_small.yaml";
  std::ofstream(p) << "montecarlo:\n  n_tau0: 3\n  n_v0: 3\n  n_tau: 2\n  measurements: 10\n"
                      "  trace_cells: [[1, 1]]\n  trace_trials: 10\n";
  return p;
}

}  // namespace

TEST(CliContract, MontecarloPriorsRoundTripThroughFuseConfig) {
  const fs::path m = scratch() / "m.json", cfg = scratch() / "priors.yaml", out = scratch() / "f.json";
  const CliRun mc =
      runCli("--config " + smallGridConfig().string() + " montecarlo --trials 200 --draw per-measurement --out " +
                 m.string() + " --out-config " + cfg.string() + " --choose we --truncation 0.002",
             true);
  ASSERT_EQ(mc.code, 0) << mc.out;
  const nlohmann::json j = readJson(m);
  const nlohmann::json& best = j.at("argmin").at("we");
  const double xi = 0.002;
  const double want_tau = best.at("tau0_sq").get<double>() / (xi * xi);
  const double want_v0 = best.at("v0").get<double>() / (xi * xi * xi * xi);

  const CliRun f = runCli("--config " + cfg.string() + " fuse " + kRobi + " --out-volume " +
                              (scratch() / "rt.pgv").string() + " --out " + out.string(),
                          true);
  ASSERT_EQ(f.code, 0) << f.out;
  const nlohmann::json p = readJson(out).at("parameters");
  EXPECT_NEAR(p.at("truncation_m").get<double>(), xi, 1e-15);
  EXPECT_NEAR(p.at("tau0_sq_normalized").get<double>(), want_tau, 1e-12 * std::max(1.0, want_tau));
  EXPECT_NEAR(p.at("v0_normalized").get<double>(), want_v0, 1e-12 * std::max(1.0, want_v0));
  // With per-measurement draws (seed 1) the WE argmin is an inner cell, so both priors are
  // non-zero and the normalization is really exercised.
  EXPECT_GT(want_tau, 0.0);
  EXPECT_GT(want_v0, 0.0);
}

TEST(CliContract, MontecarloArgminCellIsWrittenEvenWithArgminMe) {
  const fs::path m = scratch() / "m_me.json", cfg = scratch() / "priors_me.yaml";
  ASSERT_EQ(runCli("--config " + smallGridConfig().string() + " montecarlo --trials 50 --out " + m.string() +
                   " --out-config " + cfg.string() + " --truncation 0.004")
                .code,
            0);
  const nlohmann::json j = readJson(m);
  const nlohmann::json& best = j.at("argmin").at("me");
  const std::string text = slurp(cfg);
  EXPECT_NE(text.find("tau0_sq_normalized"), std::string::npos) << text;
  EXPECT_NE(text.find("argmin of ME"), std::string::npos) << text;
  EXPECT_NE(
      text.find("(" + std::to_string(best.at("l").get<int>()) + ", " + std::to_string(best.at("m").get<int>()) + ")"),
      std::string::npos)
      << text;
}

TEST(CliContract, FuseWritesOnlyTheVolumeWhenOnlyTheVolumeIsAsked) {
  const fs::path v = scratch() / "only.pgv", out = scratch() / "only.json";
  const CliRun r = runCli("fuse " + kRobi + " --out-volume " + v.string() + " --out " + out.string(), true);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(v));
  const nlohmann::json j = readJson(out);
  EXPECT_FALSE(j.at("outputs").contains("cloud"));
  EXPECT_EQ(j.at("outputs").at("volume"), v.string());
}

TEST(CliContract, CloudSigmaInMetresIsTruncationTimesNormalized) {
  const fs::path a = scratch() / "s_trunc.ply", b = scratch() / "s_m.ply", out = scratch() / "s.json";
  // sensor-model keeps points of the three fixture frames (proposed's threshold wants more).
  const std::string fuse = "fuse " + kRobi + " --variant sensor-model --out-cloud ";
  ASSERT_EQ(runCli(fuse + a.string() + " --out " + out.string()).code, 0);
  ASSERT_EQ(runCli(fuse + b.string() + " --sigma-unit m").code, 0);
  const double xi = readJson(out).at("parameters").at("truncation_m").get<double>();
  const auto pa = probgrasp::fusion::readSurfacePly(a), pb = probgrasp::fusion::readSurfacePly(b);
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_GT(pa.size(), 10u);
  for (size_t i = 0; i < pa.size(); i += 1 + pa.size() / 50) {
    EXPECT_FLOAT_EQ(pb[i].sigma, static_cast<float>(pa[i].sigma * xi)) << i;
    EXPECT_EQ(pb[i].position, pa[i].position) << i;
  }
  EXPECT_NE(slurp(a).find("sigma in truncation units"), std::string::npos);
  EXPECT_NE(slurp(b).find("sigma in metres"), std::string::npos);
}

TEST(CliContract, DeprecatedPriorKeyStillReadsWithAWarning) {
  const fs::path cfg = scratch() / "old_key.yaml", out = scratch() / "old.json";
  std::ofstream(cfg) << "fusion:\n  tau0_normalized: 0.9\n";
  const CliRun r = runCli("--config " + cfg.string() + " fuse " + kRobi + " --out-volume " +
                              (scratch() / "old.pgv").string() + " --out " + out.string(),
                          true);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("deprecated"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tau0_sq_normalized"), std::string::npos) << r.out;
  EXPECT_DOUBLE_EQ(readJson(out).at("parameters").at("tau0_sq_normalized").get<double>(), 0.9 * 0.9);
}

TEST(CliContract, CollisionMapCountsAreIntegers) {
  const fs::path map = scratch() / "m.pgcmap", out = scratch() / "cm.json";
  const CliRun r = runCli("robot collision-map build --robot jaco6 --step-deg 45 --leaf-size 10 --map " + map.string() +
                              " --out " + out.string(),
                          true);
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = readJson(out);
  for (const char* key : {"cells", "invalid_cells", "surface_cells", "grid_bytes", "file_bytes", "kdtree_file_bytes",
                          "kdtree_bytes", "peak_rss_bytes"})
    EXPECT_TRUE(j.at(key).is_number_integer()) << key << " = " << j.at(key).dump();
  // The same map answers for its own robot.
  EXPECT_EQ(runCli("robot collision-map query --robot jaco6 --map " + map.string()).code, 0);
}

TEST(CliContract, HelpNamesUnitsAndTheOldIkBudgetStaysHidden) {
  const CliRun grasp = runCli("grasp --help");
  EXPECT_NE(grasp.out.find("--ik-time-budget-s"), std::string::npos);
  EXPECT_EQ(grasp.out.find("--ik-budget "), std::string::npos) << "the old name is a hidden alias";
  const CliRun replay = runCli("replay --help");
  EXPECT_EQ(replay.out.find("(proposed variant)"), std::string::npos);
  EXPECT_NE(replay.out.find("=all"), std::string::npos) << replay.out;
  EXPECT_NE(runCli("table --help").out.find("UNTHRESHOLDED"), std::string::npos);
  EXPECT_NE(runCli("eval --help").out.find("unthresholded"), std::string::npos);
}
