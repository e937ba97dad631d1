// The planner end to end on volumes of known state: the NBV of a half-observed box is on its
// unobserved side for every gain; gains against the per-voxel identities; unreachable
// candidates are never chosen; the same numbers for any thread count; bad input errors; the
// shipped config equals the compiled-in defaults.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "explore_test_volumes.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/explore/next_best_view.hpp"
#include "probgrasp/io/yaml_json.hpp"
#include "probgrasp/robot/kinematics.hpp"

using namespace probgrasp;
using namespace probgrasp::explore;
using namespace probgrasp::explore_test;

namespace {
const GainKind kGains[] = {GainKind::AverageEntropy, GainKind::SummedEntropy, GainKind::RearSide,
                           GainKind::UnknownCount};

fusion::FusionParams proposed() {
  fusion::FusionParams fp;
  fp.variant = fusion::Variant::Proposed;
  fp.tau0_sq = 0.81;
  return fp;
}

// The candidate's horizontal direction from the box centre, dotted with the seen side.
double sideOf(const CandidateResult& c, double cx) { return c.view.T_W_C.translation().x() - cx; }
}  // namespace

TEST(Planner, NbvOfAHalfObservedBoxIsOnItsUnobservedSide) {
  for (int seen : {+1, -1}) {
    const double cx = 0.5;
    const auto vol = halfObservedBox(cx, seen);
    const ViewPlanner planner(GridGeometry::of(vol), objectBox(cx), defaultSensorIntrinsics());
    for (GainKind g : kGains) {
      const NbvResult r = planner.plan(vol, proposed(), seeingCamera(cx, seen), g);
      ASSERT_GE(r.chosen, 0) << gainName(g);
      const CandidateResult& c = *r.chosenCandidate();
      EXPECT_LT(sideOf(c, cx) * seen, 0.0)
          << gainName(g) << " seen from " << seen << " chose phi " << c.view.phi_rad * 180 / 3.14159265358979323846;
      EXPECT_GT(c.visible_voxels, 0);
      EXPECT_EQ(r.ranking.front(), r.chosen);
    }
  }
}

TEST(Planner, GainsAgreeWithThePerVoxelIdentities) {
  // Every measured voxel has W = 5: with N_u visible unknown and N_m = visible - N_u measured
  // voxels per candidate, summed-entropy = N_u H(1) + N_m H(1/6), average-entropy = that
  // divided by the visible count, and rear-side counts measured voxels (<= N_m).
  const double cx = 0.5;
  const auto vol = halfObservedBox(cx, +1);
  const ViewPlanner planner(GridGeometry::of(vol), objectBox(cx), defaultSensorIntrinsics());
  const Transform cam = seeingCamera(cx, +1);
  const NbvResult avg = planner.plan(vol, proposed(), cam, GainKind::AverageEntropy);
  const NbvResult sum = planner.plan(vol, proposed(), cam, GainKind::SummedEntropy);
  const NbvResult unk = planner.plan(vol, proposed(), cam, GainKind::UnknownCount);
  const NbvResult rear = planner.plan(vol, proposed(), cam, GainKind::RearSide);
  // Prior sigma0^2 = 1: H(u) = 1/2 ln(2 pi) + 1/2, measured 1/2 ln(2 pi / 6) + 1/2.
  const double Hu = 0.5 * std::log(2 * 3.14159265358979323846) + 0.5;
  const double Hm = 0.5 * std::log(2 * 3.14159265358979323846 / 6.0) + 0.5;
  bool some_rear = false;
  for (size_t i = 0; i < avg.candidates.size(); ++i) {
    const int64_t n = avg.candidates[i].visible_voxels;
    ASSERT_EQ(n, sum.candidates[i].visible_voxels);
    ASSERT_EQ(n, unk.candidates[i].visible_voxels);
    const double nu = unk.candidates[i].gain, nm = double(n) - nu;
    EXPECT_NEAR(sum.candidates[i].gain, nu * Hu + nm * Hm, 1e-4 * n);
    EXPECT_NEAR(avg.candidates[i].gain, (nu * Hu + nm * Hm) / double(n), 1e-5);
    EXPECT_LE(rear.candidates[i].gain, nm);
    some_rear |= rear.candidates[i].gain > 0;
  }
  EXPECT_TRUE(some_rear);
}

TEST(Planner, ThreadCountDoesNotChangeTheResult) {
  const double cx = 0.5;
  const auto vol = halfObservedBox(cx, -1);
  std::vector<NbvResult> runs;
  for (int threads : {1, 2, 3}) {
    setThreadCount(threads);
    const ViewPlanner planner(GridGeometry::of(vol), objectBox(cx), defaultSensorIntrinsics());
    runs.push_back(planner.plan(vol, proposed(), seeingCamera(cx, -1), GainKind::AverageEntropy));
  }
  setThreadCount(0);
  for (size_t k = 1; k < runs.size(); ++k) {
    EXPECT_EQ(runs[k].chosen, runs[0].chosen);
    EXPECT_EQ(runs[k].ranking, runs[0].ranking);
    for (size_t i = 0; i < runs[0].candidates.size(); ++i) {
      EXPECT_EQ(runs[k].candidates[i].visible_voxels, runs[0].candidates[i].visible_voxels);
      EXPECT_EQ(runs[k].candidates[i].gain, runs[0].candidates[i].gain);  // bit for bit
      EXPECT_EQ(runs[k].candidates[i].utility, runs[0].candidates[i].utility);
    }
  }
}

TEST(Planner, PreparedRaysAreKeptAcrossCalls) {
  const double cx = 0.5;
  const auto vol = halfObservedBox(cx, +1);
  const ViewPlanner planner(GridGeometry::of(vol), objectBox(cx), defaultSensorIntrinsics());
  EXPECT_EQ(planner.rayImage().width, 64);
  EXPECT_EQ(planner.rayImage().height, 48);
  const NbvResult a = planner.plan(vol, proposed(), seeingCamera(cx, +1), GainKind::AverageEntropy);
  const NbvResult b = planner.plan(vol, proposed(), seeingCamera(cx, -1), GainKind::AverageEntropy);
  for (size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].rays, static_cast<int64_t>(planner.rays(i).size()));
    EXPECT_GT(a.candidates[i].rays, 0);
    EXPECT_LT(a.candidates[i].rays, 64 * 48);               // only rays meeting the box are kept
    EXPECT_EQ(a.candidates[i].gain, b.candidates[i].gain);  // the gain does not depend on the camera...
  }
  EXPECT_NE(a.candidates[0].cost_rad, b.candidates[0].cost_rad);  // ...the cost does
}

TEST(Planner, UnreachableCandidatesAreNeverChosen) {
  // The box 0.75 m in front of a Panda at the origin, seen from the robot's side: the best
  // views (far side, x ~ 0.92 m) are out of reach.
  const double cx = 0.75;
  const auto vol = halfObservedBox(cx, -1);
  const robot::RobotModel panda = robot::loadRobot("panda", std::string(PROBGRASP_SOURCE_DIR) + "/configs");
  RobotState rs;
  rs.model = &panda;
  rs.q = panda.ready;
  rs.validity.table_height_m = 0.0;
  const ViewPlanner planner(GridGeometry::of(vol), objectBox(cx), defaultSensorIntrinsics());
  const NbvResult r = planner.plan(vol, proposed(), seeingCamera(cx, -1), GainKind::AverageEntropy, &rs);
  int reachable = 0;
  for (const auto& c : r.candidates) {
    EXPECT_TRUE(c.reach_checked);
    if (!c.reachable) {
      EXPECT_FALSE(c.reach_note.empty());
      continue;
    }
    ++reachable;
    // The solution puts the camera frame on the candidate.
    const Transform T = robot::framePose(panda, c.q, panda.frameId("camera"));
    EXPECT_LT((T.translation() - c.view.T_W_C.translation()).norm(), 1e-4);
    EXPECT_LT(rotationAngle(T, c.view.T_W_C), 1e-3);
  }
  ASSERT_GT(reachable, 0);
  ASSERT_LT(reachable, static_cast<int>(r.candidates.size()));
  ASSERT_FALSE(r.candidates[static_cast<size_t>(r.ranking.front())].reachable)
      << "the test needs an unreachable best view";
  ASSERT_GE(r.chosen, 0);
  EXPECT_TRUE(r.chosenCandidate()->reachable);
  for (int i : r.ranking) {
    if (i == r.chosen) break;
    EXPECT_FALSE(r.candidates[static_cast<size_t>(i)].reachable);
  }
  // Without a robot the best view is the far-side one that the arm cannot reach.
  const NbvResult free = planner.plan(vol, proposed(), seeingCamera(cx, -1), GainKind::AverageEntropy);
  EXPECT_EQ(free.chosen, r.ranking.front());
  // Out of reach altogether: nothing is chosen.
  rs.T_W_B.translation() = Eigen::Vector3d(-5, 0, 0);
  EXPECT_EQ(planner.plan(vol, proposed(), seeingCamera(cx, -1), GainKind::AverageEntropy, &rs).chosen, -1);
}

TEST(Planner, BadInputIsAClearError) {
  const double cx = 0.5;
  const auto vol = halfObservedBox(cx, +1);
  const GridGeometry grid = GridGeometry::of(vol);
  auto throwsNaming = [](auto&& f, const std::string& field) {
    try {
      f();
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "no UsageError for " << field;
  };
  const Intrinsics k = defaultSensorIntrinsics();
  // No overlap with the volume.
  throwsNaming(
      [&] { ViewPlanner(grid, Eigen::AlignedBox3d(Eigen::Vector3d(2, 2, 2), Eigen::Vector3d(2.1, 2.1, 2.1)), k); },
      "bbox");
  // Reaching outside the volume (the workspace).
  throwsNaming(
      [&] {
        ViewPlanner(grid, Eigen::AlignedBox3d(Eigen::Vector3d(0.3, -0.03, 0.0), Eigen::Vector3d(0.45, 0.03, 0.1)), k);
      },
      "bbox");
  // A camera pose that is not a rotation.
  const ViewPlanner planner(grid, objectBox(cx), k);
  Transform bad = seeingCamera(cx, +1);
  bad.linear() *= 1.1;
  throwsNaming([&] { planner.plan(vol, proposed(), bad, GainKind::AverageEntropy); }, "camera_pose");
  // A volume of another grid.
  const auto other = halfObservedBox(cx + 0.01, +1);
  throwsNaming([&] { planner.plan(other, proposed(), seeingCamera(cx, +1), GainKind::AverageEntropy); }, "volume");
  PlannerParams p;
  p.gamma = 1.5;
  throwsNaming([&] { ViewPlanner(grid, objectBox(cx), k, p); }, "gamma");
  p = {};
  p.resolution_factor = 0;
  throwsNaming([&] { ViewPlanner(grid, objectBox(cx), k, p); }, "resolution_factor");
}

TEST(Planner, ShippedConfigEqualsTheCompiledDefaults) {
  const std::string path = std::string(PROBGRASP_SOURCE_DIR) + "/configs/explore/nbv.yaml";
  PlannerParams p;
  p.gamma = 0.9;  // every key must be present to restore the defaults
  p.resolution_factor = 0.5;
  p.candidates.theta_deg = {1};
  Intrinsics k;
  k.width = 10;
  k.height = 10;
  k.fx = k.fy = 10;
  k.cx = k.cy = 5;
  applyExploreConfig(p, k, io::yamlFileToJson(path), path);
  EXPECT_EQ(p.toJson(), PlannerParams{}.toJson());
  EXPECT_EQ(k, defaultSensorIntrinsics());
  EXPECT_THROW(applyExploreConfig(p, k, nlohmann::json{{"gamma_deg", 1}}, "x.yaml"), DataError);
  EXPECT_THROW(applyExploreConfig(p, k, nlohmann::json{{"gamma", 2}}, "x.yaml"), DataError);
}
