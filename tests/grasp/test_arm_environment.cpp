// The arm's capsules at the IK solution against the fused occupied voxels (issue 14, beyond
// the thesis; lib/grasp arm_environment.hpp): an obstacle that a link of the arm passes
// through, far from the hand, must reject the grasp; without it the same grasp is accepted.
#include <gtest/gtest.h>

#include "panda_reach.hpp"
#include "planner_test_scenes.hpp"
#include "probgrasp/grasp/planner.hpp"
#include "probgrasp/robot/kinematics.hpp"
#include "probgrasp/robot/self_collision.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;
using grasp_test::FusedScene;

namespace {

const Eigen::AlignedBox3d kTarget(Eigen::Vector3d(-0.1, -0.1, 0.005), Eigen::Vector3d(0.1, 0.1, 0.2));
GripperModel panda() { return loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs"); }

// The box on the table in a volume large enough to hold the arm (base at x = -0.45 m),
// 7.5 mm voxels, every voxel measured; `obstacle_r` > 0 adds a sphere there.
FusedScene armScene(const Eigen::Vector3d& obstacle, double obstacle_r) {
  FusedScene s;
  s.params = grasp_test::simulationParams();
  s.params.voxel_size_m = 0.0075;
  s.params.truncation_m = 0.0225;
  s.params.sigma_threshold = 0.5;
  s.params.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.6, -0.3, -0.03), Eigen::Vector3d(0.15, 0.3, 0.9));
  s.analytic = grasp_test::analyticVolume(
      *s.params.bounds, s.params.voxel_size_m, s.params.truncation_m,
      [&](const Eigen::Vector3d& p) {
        double d = std::min(p.z(), grasp_test::boxSdf(p, {0, 0, 0.04}, {0.02, 0.03, 0.04}));
        if (obstacle_r > 0) d = std::min(d, (p - obstacle).norm() - obstacle_r);
        return d;
      },
      1000.f);
  return s;
}

}  // namespace

TEST(ArmEnvironment, ALinkThroughAnObstacleRejectsTheGrasp) {
  const robot::RobotModel& m = grasp_test::pandaModel();
  Reachability reach = grasp_test::pandaReach(0.05);
  GraspParams p;
  p.max_grasps = 1;
  p.execution.support_plane = grasp::SupportPlane{Eigen::Vector3d::UnitZ(), 0.0};
  const GripperModel hand = panda();
  auto plan = [&](const FusedScene& s, const GraspParams& q) {
    return planGrasps(s.volume(), s.params, kTarget, hand, grasp_test::coarseLut(), q, &reach);
  };
  // The free case: the best grasp passes the arm check.
  const FusedScene free_scene = armScene(Eigen::Vector3d::Zero(), 0.0);
  const GraspResult free = plan(free_scene, p);
  ASSERT_FALSE(free.grasps.empty());
  const Grasp& g = free.grasps[0];
  ASSERT_TRUE(g.feasible);
  ASSERT_EQ(g.checks.arm_environment, std::optional<bool>(true));
  // An obstacle on the axis of the arm capsule farthest from the TCP (a link, not the hand).
  const robot::ChainPoses fk = robot::forwardKinematics(m, g.q);
  const robot::SelfCollisionChecker checker(m);
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  double far = 0;
  for (int c = 0; c < static_cast<int>(m.capsules.size()); ++c) {
    const int frame = m.capsules[static_cast<size_t>(c)].frame;
    if (frame < 2 || frame >= m.dof()) continue;
    Eigen::Vector3d p0, p1;
    checker.capsuleInBase(fk, c, p0, p1);
    const Eigen::Vector3d mid = reach.T_W_base * (0.5 * (p0 + p1));
    const double d = (mid - g.T_W_tcp.translation()).norm();
    if (d > far && free_scene.params.bounds->contains(mid) && mid.z() > 0.1) {
      far = d;
      at = mid;
    }
  }
  ASSERT_GT(far, 0.35) << "no arm link far from the hand inside the volume";
  const FusedScene blocked_scene = armScene(at, 0.02);
  const GraspResult blocked = plan(blocked_scene, p);
  EXPECT_GE(blocked.removed.count("arm_environment"), 1u);
  for (const Grasp& b : blocked.grasps) {
    if (b.contact_index[0] == g.contact_index[0] && b.contact_index[1] == g.contact_index[1]) {
      EXPECT_FALSE(b.feasible);
    }
  }
  // The obstacle is the arm's, not the hand's: without the arm check the same grasp (same
  // pose, same joint solution) is accepted on the obstacle scene.
  GraspParams no_arm = p;
  no_arm.execution.check_arm = false;
  const GraspResult unchecked = plan(blocked_scene, no_arm);
  ASSERT_FALSE(unchecked.grasps.empty());
  EXPECT_TRUE(unchecked.grasps[0].feasible);
  EXPECT_TRUE(unchecked.grasps[0].T_W_tcp.isApprox(g.T_W_tcp, 1e-12));
  EXPECT_FALSE(unchecked.grasps[0].checks.arm_environment.has_value());
}
