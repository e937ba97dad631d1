// The loop's stop and motion decisions on scripted scenes (issue 17 "Tests"): it stops at
// the first policy step when the start view already yields a feasible grasp above P_thr,
// and a target hidden behind an occluder makes `ours` move before anything passes.
#include <gtest/gtest.h>

#include "probgrasp/geometry/procedural.hpp"
#include "sim_test_inputs.hpp"

namespace probgrasp::sim {
namespace {

// No single camera position sees both contacts of a pair with opposite normals n, -n and
// p2 = p1 - w n: it would need n.(c - p1) > 0 and n.(c - p1) < -w. Only faces that lean
// towards the camera within the friction cone (25 deg) are both visible, at >= 65 deg
// incidence, where the D435 model's sigma (3-15 cm) keeps every pair near P_fc 0 (0.000
// measured on this wedge). The stop test therefore fuses with the constant-sigma sensor
// model and a low P_thr (best P_fc from the start view: 0.147): what it checks is the
// loop's decision, not the evaluator.
struct StopAtOnce : ::testing::Test {
  SimScene scene = test::wedgeScene(20.0);  // faces lean 20 deg towards the camera above
  test::LoopFixture fx;
  std::unique_ptr<sensor::NoiseModel> constant = sensor::makeNoiseModel("constant");
  void SetUp() override {
    test::placeStartCamera(scene, 5, 180, 0.45);
    fx.in.noise_model = constant.get();
    fx.in.loop.sensor_noise = false;
    fx.in.loop.outside_is_occupied = false;
    fx.in.loop.table_plane = true;
    fx.in.loop.max_views = 5;
  }
};

TEST_F(StopAtOnce, AGraspVisibleFromTheStartViewStopsAtTheFirstPolicyStep) {
  fx.in.loop.p_threshold = 0.1;
  for (const char* policy : {"ours", "circular"}) {
    const TrialResult r = runTrial(scene, parsePolicy(policy), fx.in, 1);
    EXPECT_EQ(r.views, 1) << policy;
    EXPECT_EQ(r.frames_fused, 6) << policy;  // one policy period at 30 Hz / 5 Hz
    EXPECT_NEAR(r.st_sim_s, 0.2, 1e-9) << policy;
    ASSERT_TRUE(r.grasp) << policy;
    EXPECT_TRUE(r.grasp->feasible) << policy;
    EXPECT_GT(*r.grasp->p_fc, 0.1) << policy;
    EXPECT_TRUE(r.execution) << policy;  // executed at once (the 20 deg wedge may slip)
    EXPECT_NE(r.outcome, "abort") << policy;
  }
}

TEST_F(StopAtOnce, NoStopWhileNothingPassesTheThreshold) {
  // The same first view at P_thr 0.5: the best pair (0.147) does not pass, the loop moves on.
  fx.in.loop.p_threshold = 0.5;
  fx.in.loop.max_views = 2;
  const TrialResult r = runTrial(scene, parsePolicy("ours"), fx.in, 1);
  EXPECT_EQ(r.outcome, "abort");
  EXPECT_EQ(r.views, 2);
  EXPECT_LT(r.final_p_fc, 0.5);
}

TEST(LoopViews, AnOccludedTargetMakesTheViewsMoveAroundTheOccluder) {
  // A 5 cm cylinder (10 cm tall) 4 cm behind a 20 x 20 cm wall, seen from the wall's side.
  SimScene s = test::boxScene(Eigen::Vector3d(0.05, 0.05, 0.10), 0.1);
  s.objects[0].kind = "cylinder";
  s.objects[0].mesh = std::make_shared<TriangleMesh>(geometry::makeCylinder(0.025, 0.10, 48));
  SimObject wall = test::boxScene(Eigen::Vector3d(0.04, 0.20, 0.20), 0.5).objects[0];
  wall.T_W_O.translation() = Eigen::Vector3d(0.42, 0.0, 0.10);
  wall.id = 2;
  s.objects.push_back(wall);
  test::placeStartCamera(s, 50, 180, 0.45);
  ASSERT_EQ(visiblePixels(s, s.T_W_camera_start)[0], 0);  // hidden from the start view
  ASSERT_GT(visiblePixels(s, s.T_W_camera_start)[1], 0);

  test::LoopFixture fx;
  fx.in.loop.sensor_noise = false;
  fx.in.loop.outside_is_occupied = false;
  fx.in.loop.table_plane = true;
  fx.in.loop.nbv_theta_deg = {45, 70};
  fx.in.loop.max_views = 45;
  const TrialResult r = runTrial(s, parsePolicy("ours"), fx.in, 2);
  // Nothing of the target was seen at the first step, so nothing passed there; the views
  // moved around the wall (9 s at 5 cm/s) and uncovered the target (first seen at step
  // 40 of this seed; bench/sim/RESULTS.md has the whole path).
  ASSERT_EQ(r.policy_poses.size(), 45u);
  EXPECT_EQ(r.outcome, "abort");
  EXPECT_GT(r.distance_m, 0.3);
  EXPECT_EQ(visiblePixels(s, r.policy_poses.front())[0], 0);
  int seen = 0;
  for (const Transform& T : r.policy_poses) seen = std::max(seen, visiblePixels(s, T)[0]);
  EXPECT_GT(seen, 100) << "the views did not move around the occluder";

  fx.in.loop.max_views = 1;
  const TrialResult once = runTrial(s, parsePolicy("ours"), fx.in, 2);
  EXPECT_EQ(once.final_p_fc, 0.0);  // no contact pair of the target at the start view
  EXPECT_EQ(once.last_plan["pairs"], 0);
}

TEST(LoopViews, ATargetTallerThanTheWorkspaceIsEvaluatedInsideIt) {
  // 0.29 m tall: its box + 1 cm margin reaches 4 cm above the 0.3 m cube (table - 3 cm
  // .. + 27 cm); the planner refused that box and the whole run stopped (seed 2, single).
  SimScene s = test::boxScene(Eigen::Vector3d(0.05, 0.06, 0.29), 0.1);
  test::placeStartCamera(s, 50, 180, 0.45);
  test::LoopFixture fx;
  fx.in.loop.max_views = 1;
  ASSERT_GT(s.targetObject().worldBounds().max().z() + fx.in.loop.bbox_margin_m,
            trialWorkspace(s, fx.in.loop).max().z() + 0.01);
  const TrialResult r = runTrial(s, parsePolicy("initial-view"), fx.in, 1);
  EXPECT_EQ(r.views, 1);
  EXPECT_EQ(r.outcome, "abort");
}

}  // namespace
}  // namespace probgrasp::sim
