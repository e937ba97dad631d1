// The closed loop: determinism for any thread count, the abort after the view limit (with
// the timeline's frame count, simulated time and 5 cm/s path), policy names, bad inputs.
#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "sim_test_inputs.hpp"

namespace probgrasp::sim {
namespace {

TEST(Loop, PolicyAndSetupNames) {
  EXPECT_EQ(parsePolicy("initial-view").motion, Motion::InitialView);
  EXPECT_EQ(parsePolicy("forced-12").forced_views, 12);
  EXPECT_EQ(parsePolicy("cluster").evaluator, grasp::Evaluator::Cluster);
  EXPECT_EQ(parsePolicy("antipodal-energy").evaluator, grasp::Evaluator::AntipodalEnergy);
  EXPECT_EQ(parsePolicy("ours").motion, Motion::NextBestView);
  EXPECT_EQ(parsePolicy("ours-rs").gain, explore::GainKind::RearSide);
  EXPECT_EQ(parsePolicy("ours-unknown").gain, explore::GainKind::UnknownCount);
  EXPECT_EQ(parsePolicy("cluster").motion, Motion::NextBestView);
  for (const char* bad : {"", "nope", "forced-", "forced-0", "forced-x", "forced-3a", "ours-x"})
    EXPECT_THROW(parsePolicy(bad), UsageError) << bad;
  EXPECT_EQ(parseSetup("clutter"), Setup::Clutter);
  EXPECT_THROW(parseSetup("tabletop"), UsageError);
}

TEST(Loop, AbortsAfterTheViewLimit) {
  // A 12 cm cube: wider than the 8 cm opening in every direction, never graspable.
  SimScene s = test::boxScene(Eigen::Vector3d(0.12, 0.12, 0.12), 0.2);
  test::placeStartCamera(s, 50, 180, 0.45);
  test::LoopFixture fx;
  fx.in.loop.max_views = 3;
  const TrialResult r = runTrial(s, parsePolicy("circular"), fx.in, 7);
  EXPECT_EQ(r.outcome, "abort");
  EXPECT_EQ(r.views, 3);
  EXPECT_EQ(r.frames_fused, 18);  // 30 Hz / 5 Hz = 6 frames per view
  EXPECT_NEAR(r.st_sim_s, 0.6, 1e-9);
  EXPECT_NEAR(r.distance_m, 0.05 * 0.6, 1e-3);  // 5 cm/s
  EXPECT_FALSE(r.execution);
}

TEST(Loop, SameSeedSameLineForAnyThreadCount) {
  SimScene s = test::boxScene(Eigen::Vector3d(0.05, 0.06, 0.12), 0.1);
  test::placeStartCamera(s, 50, 180, 0.45);
  test::LoopFixture fx;
  fx.in.loop.max_views = 4;
  setThreadCount(1);
  const std::string a = toJson(runTrial(s, parsePolicy("circular"), fx.in, 3), false).dump();
  setThreadCount(2);
  const std::string b = toJson(runTrial(s, parsePolicy("circular"), fx.in, 3), false).dump();
  setThreadCount(0);
  EXPECT_EQ(a, b);
  const std::string c = toJson(runTrial(s, parsePolicy("circular"), fx.in, 4), false).dump();
  EXPECT_NE(a, c);  // another noise seed, other frames
}

TEST(Loop, NextBestViewMovesTheCameraAtTheLinearSpeedAndIsDeterministic) {
  SimScene s = test::boxScene(Eigen::Vector3d(0.12, 0.12, 0.12), 0.2);  // never graspable
  test::placeStartCamera(s, 50, 180, 0.45);
  test::LoopFixture fx;
  fx.in.loop.max_views = 3;
  const TrialResult a = runTrial(s, parsePolicy("ours"), fx.in, 5);
  EXPECT_EQ(a.outcome, "abort");
  EXPECT_EQ(a.views, 3);
  // Two policy periods of motion after the first plan, at most 5 cm/s.
  EXPECT_GT(a.distance_m, 0.0);
  EXPECT_LE(a.distance_m, 0.05 * 0.4 + 1e-3);
  EXPECT_EQ(toJson(a, false).dump(), toJson(runTrial(s, parsePolicy("ours"), fx.in, 5), false).dump());
}

TEST(Loop, BadInputsAreErrors) {
  SimScene s = test::boxScene(Eigen::Vector3d(0.05, 0.06, 0.12), 0.1);
  test::LoopFixture fx;
  TrialInputs in = fx.in;
  in.loop.width_px = 100;
  EXPECT_THROW(runTrial(s, parsePolicy("circular"), in, 1), UsageError);
  in = fx.in;
  in.loop.max_views = 0;
  EXPECT_THROW(runTrial(s, parsePolicy("circular"), in, 1), UsageError);
  in = fx.in;
  in.noise_model = nullptr;
  EXPECT_THROW(runTrial(s, parsePolicy("circular"), in, 1), UsageError);
}

}  // namespace
}  // namespace probgrasp::sim
