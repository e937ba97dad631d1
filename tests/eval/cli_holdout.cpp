// `probgrasp eval --holdout K` and `probgrasp raycast --spec S --frame K` through the built
// binary, on dir: datasets written by the test from the analytic scene (holdout_scene.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "holdout_scene.hpp"
#include "probgrasp/io/depth_png.hpp"
#include "probgrasp/io/directory_format.hpp"

namespace fs = std::filesystem;
using namespace probgrasp;
using probgrasp::test_support::runCli;
using probgrasp::test_support::slurp;

namespace {
const fs::path& scratch() {
  static const fs::path d = test_support::makeScratchDir("holdout-cli");
  return d;
}
/// dir:A (clean) and dir:B (held-out frame 5 shifted by 1 cm), written once per process.
std::string spec(const std::string& which) {
  const fs::path dir = scratch() / which;
  if (!fs::exists(dir)) {
    const InMemorySequence seq =
        which == "A" ? holdout_test::scene({}, 0, "sphere-A") : holdout_test::scene({5}, 0.01, "sphere-B");
    io::writeDirectoryDataset(seq, dir);
  }
  return "dir:" + dir.string();
}
const std::string kFusion = " --voxel-size 0.004 --truncation 0.012 --sensor constant --log-level error";
}  // namespace

TEST(EvalHoldoutCli, TableJsonShardsAndMerge) {
  const fs::path d = scratch();
  const std::string common =
      " eval --holdout 3 --variants proposed,traditional " + spec("A") + " " + spec("B") + kFusion;
  const auto full = runCli(common + " --out " + (d / "full.json").string());
  ASSERT_EQ(full.code, 0) << full.out;
  const auto j = nlohmann::json::parse(slurp(d / "full.json"));
  EXPECT_EQ(j.at("kind"), "probgrasp-eval-holdout-results");
  ASSERT_EQ(j.at("results").size(), 4u);
  for (const auto& r : j.at("results")) {
    SCOPED_TRACE(r.at("scene").get<std::string>() + "/" + r.at("variant").get<std::string>());
    EXPECT_EQ(r.at("held_out_frames"), nlohmann::json({2, 5, 8}));
    EXPECT_GT(r.at("coverage_pct").get<double>(), 90.0);
    const double mean = r.at("mean_abs_error_mm").get<double>();
    // A: noise-free, below a voxel. B: one held-out frame of three is 1 cm off.
    if (r.at("scene") == "sphere-A") EXPECT_LT(mean, 4.0);
    if (r.at("scene") == "sphere-B") EXPECT_NEAR(mean, 10.0 / 3, 1.5);
    EXPECT_FALSE(r.at("sigma_calibration").empty());
  }
  // Shards merge to the single run's bytes.
  for (const char* s : {"1/2", "2/2"}) {
    const auto r =
        runCli(common + " --shard " + s + " --out " + (d / (std::string("shard") + s[0] + ".json")).string());
    ASSERT_EQ(r.code, 0) << r.out;
  }
  const auto m = runCli(" merge " + (d / "shard2.json").string() + " " + (d / "shard1.json").string() + " --out " +
                        (d / "merged.json").string());
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_EQ(slurp(d / "merged.json"), slurp(d / "full.json"));
  // The tables: eval prints the same bytes as `table --kind holdout`.
  const auto printed = runCli(common);
  ASSERT_EQ(printed.code, 0);
  const auto table = runCli(" table --kind holdout " + (d / "full.json").string());
  ASSERT_EQ(table.code, 0) << table.out;
  EXPECT_NE(printed.out.find(table.out), std::string::npos) << printed.out << "\n---\n" << table.out;
  EXPECT_NE(table.out.find("| Total |"), std::string::npos);
  const auto tex = runCli(" table --kind holdout --format latex " + (d / "shard1.json").string() + " " +
                          (d / "shard2.json").string());
  ASSERT_EQ(tex.code, 0);
  EXPECT_NE(tex.out.find("\\begin{tabular}"), std::string::npos);
  const auto cal = runCli(" table --kind holdout-calibration --format csv " + (d / "full.json").string());
  ASSERT_EQ(cal.code, 0);
  EXPECT_NE(cal.out.find("sphere-A,proposed,1,"), std::string::npos) << cal.out;
  // An eval results file is not a holdout one.
  const auto wrong = runCli(" table --kind holdout " + (d / "nope.json").string());
  EXPECT_NE(wrong.code, 0);
}

TEST(EvalHoldoutCli, UsageErrors) {
  const std::string base = " eval --variants proposed " + spec("A") + kFusion;
  for (const char* k : {"1", "0", "-3", "10"}) {
    const auto r = runCli(base + " --holdout " + k, true);
    EXPECT_EQ(r.code, 2) << k << ": " << r.out;
    EXPECT_NE(r.out.find("--holdout"), std::string::npos) << r.out;
  }
  const auto ply = runCli(base + " --holdout 3 --export-ply " + (scratch() / "ply").string(), true);
  EXPECT_EQ(ply.code, 2);
  EXPECT_NE(ply.out.find("--export-ply"), std::string::npos) << ply.out;
}

TEST(RaycastCli, SpecFrameRendersTheDatasetView) {
  const fs::path d = scratch();
  const std::string vol = (d / "A.pgv").string();
  const auto fuse = runCli(" fuse " + spec("A") + " --variant proposed --voxel-size 0.004 --truncation 0.012 " +
                           "--out-volume " + vol + " --out " + (d / "fuse.json").string());
  ASSERT_EQ(fuse.code, 0) << fuse.out;
  const std::string png = (d / "frame4.png").string();
  const auto r = runCli(" raycast --volume " + vol + " --spec " + spec("A") + " --frame 4 --depth-unit 0.0001 --out " +
                        png + " --out-json " + (d / "ray.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(slurp(d / "ray.json"));
  EXPECT_EQ(j.at("frame"), 4);
  EXPECT_EQ(j.at("width"), 64);
  EXPECT_GT(j.at("hits").get<double>(), 0.9 * 64 * 48);
  EXPECT_FALSE(j.contains("warnings"));
  EXPECT_EQ(j.at("depth_unit_m"), 0.0001);
  // The rendered depth (0.1 mm counts) against the exact depth of frame 4.
  const DepthImage rendered = io::readDepthPng(png, 0.0001);
  const DepthFrame exact = holdout_test::sceneFrame(4);
  std::vector<double> err;
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u)
      if (rendered(u, v) > 0) err.push_back(std::abs(rendered(u, v) - exact.depth(u, v)));
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  EXPECT_LT(err[err.size() / 2], 0.002);
  // The same view at 1 mm counts: the counts differ by the unit, the depth by < 0.5 mm.
  const std::string png_mm = (d / "frame4_mm.png").string();
  ASSERT_EQ(runCli(" raycast --volume " + vol + " --spec " + spec("A") + " --frame 4 --out " + png_mm + " --out-json " +
                   (d / "ray_mm.json").string())
                .code,
            0);
  const DepthImage mm = io::readDepthPng(png_mm, 0.001);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u)
      if (rendered(u, v) > 0) ASSERT_NEAR(mm(u, v), rendered(u, v), 0.00051);
}

TEST(RaycastCli, ZeroHitsWarnsAndBadFlagsAreUsageErrors) {
  const fs::path d = scratch();
  const std::string vol = (d / "A0.pgv").string();
  ASSERT_EQ(runCli(" fuse " + spec("A") + " --variant proposed --voxel-size 0.004 --truncation 0.012 --out-volume " +
                   vol + " --out " + (d / "fuse0.json").string())
                .code,
            0);
  const std::string out = " --out " + (d / "none.png").string();
  // No voxel has W above 1e9: nothing is hit.
  const auto none = runCli(" raycast --volume " + vol + " --spec " + spec("A") + " --frame 0 --min-weight 1e9" + out +
                               " --out-json " + (d / "none.json").string(),
                           true);
  ASSERT_EQ(none.code, 0) << none.out;
  EXPECT_NE(none.out.find("no ray hit"), std::string::npos) << none.out;
  const auto j = nlohmann::json::parse(slurp(d / "none.json"));
  EXPECT_EQ(j.at("hits"), 0);
  ASSERT_TRUE(j.contains("warnings"));
  EXPECT_NE(j.at("warnings")[0].get<std::string>().find("no ray hit"), std::string::npos);
  const std::string base = " raycast --volume " + vol + " --spec " + spec("A");
  for (const std::string bad :
       {" --frame 9", " --frame -1", " --frame 1 --depth-unit 0", " --frame 1 --depth-unit -0.001",
        " --frame 1 --depth-unit nan", " --frame 1 --depth-unit inf", " --frame 1 --depth-unit 2", "",
        " --frame 1 --pose p.txt"}) {
    const auto r = runCli(base + bad + out, true);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.out;
  }
  EXPECT_EQ(runCli(" raycast --volume " + vol + " --frame 1" + out).code, 2);  // --frame without --spec
}
