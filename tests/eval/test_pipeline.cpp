// The 3.3.1 protocol end to end on a small ROBI-layout fixture: a sphere and a box on a
// table, rendered from 6 views, written with io::writeRobiScene (noisy + GT recordings).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/look_at.hpp"
#include "probgrasp/eval/pipeline.hpp"
#include "probgrasp/eval/table.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/geometry/procedural.hpp"
#include "probgrasp/geometry/renderer.hpp"
#include "probgrasp/io/robi.hpp"
#include "probgrasp/io/yaml_json.hpp"

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

using namespace probgrasp;
using namespace probgrasp::eval;
namespace fs = std::filesystem;

namespace {

// Writes ROOT/Fixture/Scene_N; noise_m = 0 makes the noisy recording equal to the GT one.
fs::path writeFixture(const std::string& name, double noise_m, bool with_gt, bool blank_noisy = false) {
  const fs::path root = fs::path(PROBGRASP_TEST_TMP) / "eval_pipeline" / name;
  fs::remove_all(root);
  io::RobiSceneData d;
  d.object_name = "Fixture";
  d.scene_number = 1;
  d.sensor = "Ensenso";
  d.category = "matte";
  d.intrinsics.width = 160;
  d.intrinsics.height = 128;
  d.intrinsics.fx = d.intrinsics.fy = 200;
  d.intrinsics.cx = 79.5;
  d.intrinsics.cy = 63.5;
  d.intrinsics.depth_unit_m = 3.125e-5;
  auto sphere = std::make_shared<TriangleMesh>(geometry::makeSphere(0.02, 3));
  auto box = std::make_shared<TriangleMesh>(geometry::makeBox({0.03, 0.03, 0.03}));
  auto table = std::make_shared<TriangleMesh>(geometry::makePlane(0.3));
  ObjectInstance s{"sphere", "matte", 1, Transform::Identity(), sphere, ""};
  s.T_W_O.translation() = Eigen::Vector3d(-0.025, 0, 0.02);
  ObjectInstance b{"box", "matte", 2, Transform::Identity(), box, ""};
  b.T_W_O.translation() = Eigen::Vector3d(0.025, 0, 0.015);
  ObjectInstance t{"table", "", -1, Transform::Identity(), table, ""};
  d.scene.objects = {s, b};
  d.scene.fixtures = {t};
  geometry::Renderer r;
  for (const auto& o : d.scene.objects) r.add({o.mesh.get(), o.T_W_O, o.id, 1});
  r.add({table.get(), t.T_W_O, -1, 0});
  r.build();
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 6; ++i) {
    const double az = i * M_PI / 3, el = 60.0 * M_PI / 180;
    const Eigen::Vector3d eye(0.25 * std::cos(el) * std::cos(az), 0.25 * std::cos(el) * std::sin(az),
                              0.25 * std::sin(el));
    DepthFrame f;
    f.index = i;
    f.T_W_C = lookAt(eye, {0, 0, 0.015});
    const RenderedView v = r.render(d.intrinsics, f.T_W_C, 2.0);
    f.depth = v.depth;
    DepthFrame g = f;
    for (auto& z : f.depth.pixels())
      if (z > 0) z = blank_noisy ? 0.f : static_cast<float>(z + noise_m * n(rng));
    d.frames.push_back(f);
    if (with_gt) d.gt_frames.push_back(g);
  }
  io::writeRobiScene(d, root);
  return root / "Fixture" / "Scene_1";
}

EvalParams params() {
  EvalParams p;
  p.variants = {fusion::Variant::Proposed, fusion::Variant::BylowConst};
  p.fusion = {{"voxel_size_m", 0.002}, {"truncation_m", 0.006}, {"sensor", "constant"}};
  p.config_dir = std::string(PROBGRASP_SOURCE_DIR) + "/configs";
  return p;
}

EvalScene sceneAt(const fs::path& dir, const std::string& name) {
  EvalScene s;
  s.spec = "robi:" + dir.string() + "?sensor=Ensenso";
  s.name = name;
  s.bin = "low";
  return s;
}
}  // namespace

TEST(EvalPipeline, IdenticalRecordingsScorePerfectly) {
  // Noisy == GT: every variant must reproduce its own GT reconstruction exactly.
  const fs::path dir = writeFixture("identical", 0.0, true);
  const auto rs = evaluateScene(sceneAt(dir, "identical"), params());
  ASSERT_EQ(rs.size(), 2u);
  for (const auto& r : rs) {
    EXPECT_GT(r.reconstruction.counts.n_gt_points, 100u) << r.variant;
    EXPECT_EQ(r.reconstruction.counts.n_points, r.reconstruction.counts.n_gt_points);
    EXPECT_DOUBLE_EQ(r.reconstruction.point_distance_m, 0.0);
    EXPECT_DOUBLE_EQ(r.reconstruction.outlier_fraction, 0.0);
    EXPECT_DOUBLE_EQ(r.reconstruction.completeness, 1.0);
    EXPECT_DOUBLE_EQ(r.reconstruction.fscore, 1.0);
    EXPECT_EQ(r.category, "matte");  // from the dataset's metadata
    EXPECT_EQ(r.bin, "low");
    ASSERT_FALSE(r.tanks_and_temples.empty());
    EXPECT_DOUBLE_EQ(r.tanks_and_temples[0].fscore, 1.0);
  }
}

TEST(EvalPipeline, NoisyRecordingGivesPlausibleMetricsAndMaskShrinks) {
  const fs::path dir = writeFixture("noisy", 0.001, true);
  EvalParams p = params();
  const auto rs = evaluateScene(sceneAt(dir, "noisy"), p);
  for (const auto& r : rs) {
    EXPECT_GT(r.reconstruction.counts.n_points, 0u);
    EXPECT_GT(r.reconstruction.point_distance_m, 0.0);
    EXPECT_LT(r.reconstruction.point_distance_m, 0.002);
    EXPECT_GT(r.reconstruction.completeness, 0.3);
    EXPECT_GT(r.uncertainty.me_m, 0.0);
    EXPECT_TRUE(std::isfinite(r.uncertainty.we_over_me));
    EXPECT_GE(r.n_points_unthresholded, r.reconstruction.counts.n_points);
    EXPECT_EQ(r.error_vs_sigma.size(), 16u);
  }
  // A tighter object distance keeps fewer GT points (the table is excluded either way).
  p.object_distance_m = 0.001;
  const auto tight = evaluateScene(sceneAt(dir, "noisy"), p);
  EXPECT_LT(tight[0].reconstruction.counts.n_gt_points, rs[0].reconstruction.counts.n_gt_points);
}

TEST(EvalPipeline, DeterministicForJobsAndShards) {
  const fs::path a = writeFixture("det_a", 0.001, true);
  const fs::path b = writeFixture("det_b", 0.0005, true);
  const std::vector<EvalScene> scenes = {sceneAt(a, "a"), sceneAt(b, "b")};
  EvalParams p = params();
  p.variants = {fusion::Variant::Proposed};
  const std::string one = runEvaluation(scenes, p).dump();
  p.jobs = 2;
  EXPECT_EQ(one, runEvaluation(scenes, p).dump());
  // Shards 1/2 and 2/2 merge to the full results (and the same tables).
  p.jobs = 1;
  p.shard_count = 2;
  p.shard_index = 1;
  const auto s1 = resultsFromJson(runEvaluation(scenes, p), "s1");
  p.shard_index = 2;
  const auto s2 = resultsFromJson(runEvaluation(scenes, p), "s2");
  EXPECT_EQ(s1.size(), 1u);
  const auto merged = mergeResults({s1, s2}, {"s1", "s2"});
  const auto full = resultsFromJson(nlohmann::json::parse(one), "full");
  EXPECT_EQ(renderTable(merged, {}), renderTable(full, {}));
}

TEST(EvalPipeline, MissingGroundTruthRecordingIsADataError) {
  const fs::path dir = writeFixture("no_gt", 0.001, false);
  try {
    evaluateScene(sceneAt(dir, "no_gt"), params());
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("gt=1"), std::string::npos) << e.what();
  }
  EvalScene already = sceneAt(dir, "x");
  already.spec += "&gt=1";
  EXPECT_THROW(evaluateScene(already, params()), UsageError);
}

TEST(EvalPipeline, EmptyNoisyCloudIsScoredNotCrashed) {
  const fs::path dir = writeFixture("blank", 0.0, true, true);
  const auto rs = evaluateScene(sceneAt(dir, "blank"), params());
  for (const auto& r : rs) {
    EXPECT_EQ(r.reconstruction.counts.n_points, 0u);
    EXPECT_DOUBLE_EQ(r.reconstruction.completeness, 0.0);
    EXPECT_TRUE(std::isnan(r.uncertainty.me_m));
  }
}

TEST(EvalPipeline, SceneListBuildsRobiSpecs) {
  const fs::path dir = fs::path(PROBGRASP_TEST_TMP) / "eval_pipeline";
  fs::create_directories(dir);
  const fs::path list = dir / "list.yaml";
  std::ofstream(list) << "root: data\nsensor: Ensenso\nfusion: {voxel_size_m: 0.0005}\n"
                         "metrics: {inlier_threshold_m: 0.002}\ncategories: {Gear: large_size}\n"
                         "scenes:\n  - {object: Gear, scene: 3, bin: full, fusion: {truncation_m: 0.002}}\n";
  const SceneList l = loadSceneList(list.string());
  ASSERT_EQ(l.scenes.size(), 1u);
  EXPECT_EQ(l.scenes[0].spec, "robi:" + (dir / "data" / "Gear" / "Scene_3").string() + "?sensor=Ensenso");
  EXPECT_EQ(l.scenes[0].category, "large_size");
  EXPECT_EQ(l.scenes[0].bin, "full");
  EXPECT_DOUBLE_EQ(l.scenes[0].fusion["voxel_size_m"].get<double>(), 0.0005);
  EXPECT_DOUBLE_EQ(l.scenes[0].fusion["truncation_m"].get<double>(), 0.002);
  EXPECT_DOUBLE_EQ(*l.inlier_threshold_m, 0.002);
  const SceneList o = loadSceneList(list.string(), "/elsewhere");
  EXPECT_EQ(o.scenes[0].spec, "robi:/elsewhere/Gear/Scene_3?sensor=Ensenso");
  std::ofstream(dir / "bad.yaml") << "scenes:\n  - {object: Gear, scene: 1, bin: half}\nroot: x\n";
  EXPECT_THROW(loadSceneList((dir / "bad.yaml").string()), DataError);
  std::ofstream(dir / "typo.yaml") << "scnes: []\n";
  EXPECT_THROW(loadSceneList((dir / "typo.yaml").string()), DataError);
  // The shipped list parses.
  const SceneList robi = loadSceneList(std::string(PROBGRASP_SOURCE_DIR) + "/eval/robi.yaml");
  EXPECT_FALSE(robi.scenes.empty());
  EXPECT_DOUBLE_EQ(robi.fusion["voxel_size_m"].get<double>(), 0.0005);
}

// Every fusion section the repository ships (the main job's configs/eval/synth_bin.yaml,
// eval/robi.yaml, configs/fusion/*.yaml) loads without a warning: a user running the main job
// must not be told to rename keys in our own files.
TEST(EvalPipeline, ShippedFusionConfigsUseCurrentKeys) {
  std::vector<fs::path> files = {fs::path(PROBGRASP_SOURCE_DIR) / "configs/eval/synth_bin.yaml",
                                 fs::path(PROBGRASP_SOURCE_DIR) / "eval/robi.yaml"};
  for (const auto& e : fs::directory_iterator(fs::path(PROBGRASP_SOURCE_DIR) / "configs/fusion"))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::ostringstream log;
  auto previous = spdlog::default_logger();
  auto capture = std::make_shared<spdlog::logger>("capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(log));
  capture->set_level(spdlog::level::warn);
  spdlog::set_default_logger(capture);
  int sections = 0;
  for (const auto& f : files) {
    const nlohmann::json j = io::yamlFileToJson(f.string());
    if (!j.contains("fusion")) continue;
    fusion::FusionParams p;
    fusion::applyFusionConfig(p, j["fusion"], f.string());
    ++sections;
  }
  spdlog::set_default_logger(previous);
  EXPECT_GE(sections, 3);
  EXPECT_EQ(log.str(), "");
}

TEST(EvalPipeline, ShardSyntax) {
  int i = 0, n = 0;
  parseShard("2/3", i, n);
  EXPECT_EQ(i, 2);
  EXPECT_EQ(n, 3);
  EXPECT_THROW(parseShard("0/3", i, n), UsageError);
  EXPECT_THROW(parseShard("4/3", i, n), UsageError);
  EXPECT_THROW(parseShard("a/b", i, n), UsageError);
  std::vector<EvalScene> s(5);
  for (int k = 0; k < 5; ++k) s[k].name = std::to_string(k);
  const auto b = selectShard(s, 2, 2);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].name, "1");
  EXPECT_EQ(b[1].name, "3");
}

TEST(EvalPipeline, MeanErrorDoesNotDependOnTheExtractionThreshold) {
  // ME / WE score the unthresholded noisy cloud against the unthresholded GT cloud, so
  // the extraction threshold (which thins the thresholded GT cloud S of Table 4) must
  // not move them. With S as the reference, a stricter threshold left gaps in S and
  // raised ME (the variant with the strictest rule looked like the worst fusion).
  const fs::path dir = writeFixture("threshold", 0.001, true);
  EvalParams p = params();
  p.variants = {fusion::Variant::Proposed};
  const auto loose = evaluateScene(sceneAt(dir, "threshold"), p);
  p.fusion["sigma_threshold_normalized"] = 0.25;  // the default is about 0.53 here
  const auto strict = evaluateScene(sceneAt(dir, "threshold"), p);
  ASSERT_EQ(loose.size(), 1u);
  ASSERT_EQ(strict.size(), 1u);
  // The stricter rule did thin S (else the test would prove nothing) ...
  EXPECT_LT(strict[0].reconstruction.counts.n_gt_points, loose[0].reconstruction.counts.n_gt_points / 2 + 1);
  EXPECT_GT(strict[0].reconstruction.counts.n_gt_points, 0u);
  // ... and ME / WE are the same numbers.
  EXPECT_GT(loose[0].uncertainty.me_m, 0.0);
  EXPECT_DOUBLE_EQ(strict[0].uncertainty.me_m, loose[0].uncertainty.me_m);
  EXPECT_DOUBLE_EQ(strict[0].uncertainty.we_m, loose[0].uncertainty.we_m);
}

// Issue 18 part 4: with pixel_mask common every variant fuses the same pixels of the noisy
// recording (and of the GT one); with own the count-weighted ones fuse more (no normal or
// incidence cut). The results carry the counts, and the reasons add up to the total.
TEST(EvalPipeline, CommonPixelMaskGivesEveryVariantTheSamePixels) {
  const fs::path dir = writeFixture("pixel_mask", 0.001, true);
  EvalParams p = params();
  p.variants = {fusion::Variant::Proposed, fusion::Variant::SensorModel, fusion::Variant::BylowConst,
                fusion::Variant::Traditional};
  for (const char* mask : {"common", "own"}) {
    SCOPED_TRACE(mask);
    p.fusion["pixel_mask"] = mask;
    const auto rs = evaluateScene(sceneAt(dir, "pixel_mask"), p);
    ASSERT_EQ(rs.size(), 4u);
    for (const char* which : {"pixel_counts", "pixel_counts_gt"}) {
      const auto used = [&](size_t i) { return rs[i].fusion_parameters.at(which).at("used").get<std::uint64_t>(); };
      for (size_t i = 0; i < rs.size(); ++i) {
        const auto& c = rs[i].fusion_parameters.at(which);
        std::uint64_t reasons = 0;
        for (const auto& [reason, n] : c.at("rejected").items()) reasons += n.get<std::uint64_t>();
        EXPECT_EQ(reasons, c.at("rejected_total").get<std::uint64_t>());
        EXPECT_EQ(c.at("used").get<std::uint64_t>() + reasons + c.at("no_depth").get<std::uint64_t>(),
                  c.at("total").get<std::uint64_t>());
        EXPECT_EQ(rs[i].fusion_parameters.at("pixel_mask"), mask);
      }
      EXPECT_EQ(used(0), used(1));  // the sensor variants: the same cuts either way
      if (std::string(mask) == "common") {
        EXPECT_EQ(used(2), used(0));
        EXPECT_EQ(used(3), used(0));
      } else {
        EXPECT_GT(used(2), used(0));  // the fixture has depth edges: some pixels have no normal
        EXPECT_EQ(used(3), used(2));
      }
    }
  }
}
