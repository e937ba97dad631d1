// The loop with the simulated arm: the camera is the arm's (its start configuration's
// forward kinematics, moving at most at the linear speed), the trial line carries the arm's
// counters and is the same bytes for the same seed.
#include <gtest/gtest.h>

#include "probgrasp/robot/kinematics.hpp"
#include "sim_test_inputs.hpp"
#include "sim_test_robot.hpp"

namespace probgrasp::sim {
namespace {

using test::panda;

TEST(LoopArm, TheCameraIsTheArmsAndTheLineIsDeterministic) {
  SimScene s = test::boxScene(Eigen::Vector3d(0.12, 0.12, 0.12), 0.2);  // never graspable
  test::placeStartCamera(s, 30, 180, 0.5);
  test::LoopFixture fx;
  fx.in.loop.max_views = 3;
  fx.in.arm_robot = &panda();
  const TrialResult r = runTrial(s, parsePolicy("circular"), fx.in, 7);
  EXPECT_EQ(r.outcome, "abort");
  EXPECT_EQ(r.views, 3);
  ASSERT_FALSE(r.arm.is_null());
  // 0.6 s at 1 kHz, plus a partial period at each of the 18 frame times off the 1 ms grid.
  EXPECT_GE(r.arm["control_steps"].get<long>(), 600);
  EXPECT_LE(r.arm["control_steps"].get<long>(), 618);
  // The first frame is taken at the start configuration's camera.
  const std::vector<double> q0 = r.arm["start_q_rad"].get<std::vector<double>>();
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(q0.data(), static_cast<Eigen::Index>(q0.size()));
  const Transform T0 = robot::framePose(panda(), q, panda().frameId("camera"));
  ASSERT_FALSE(r.camera_path.empty());
  EXPECT_TRUE(r.camera_path.front().isApprox(T0, 1e-12));
  EXPECT_LT((T0.translation() - s.T_W_camera_start.translation()).norm(), 1e-4);  // reachable: not moved
  // The end-effector distance is the arm camera's path: moving, at most 5 cm/s.
  EXPECT_GT(r.distance_m, 0.01);
  EXPECT_LE(r.distance_m, 0.05 * 0.6 * 1.02);
  EXPECT_EQ(toJson(r, false).dump(), toJson(runTrial(s, parsePolicy("circular"), fx.in, 7), false).dump());
}

}  // namespace
}  // namespace probgrasp::sim
