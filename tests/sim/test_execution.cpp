// Bullet grasp execution: an aligned grasp holds, a misaligned one slips at the thesis's
// friction, the same input gives the same result, bad input is an error; the analytic
// check agrees.
#include <gtest/gtest.h>

#include <cstring>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/sim/execution.hpp"
#include "sim_test_scenes.hpp"

namespace probgrasp::sim {
namespace {

const Eigen::Vector3d kBox(0.05, 0.06, 0.12);

TEST(Execution, AlignedTopGraspOnABoxHolds) {
  const SimScene s = test::boxScene(kBox, 0.1);
  const auto g = test::pandaHand();
  const Transform T = test::topGrasp(Eigen::Vector3d(0.5, 0, 0.10), 0.0);
  PhysicsParams p;
  const ExecutionResult r = executeGrasp(s, g, T, 0.08, p);
  EXPECT_TRUE(r.success) << toJson(r).dump();
  EXPECT_GT(r.target_rise_m, 0.09);
  EXPECT_NEAR(r.final_opening_m, kBox.x(), 0.004);
  const AnalyticCheck c = analyticGraspCheck(s, g, T, 0.08, p.fingerContactFriction());
  EXPECT_TRUE(c.ok()) << toJson(c).dump();
  EXPECT_NEAR(c.angle_deg[0], 0.0, 1e-6);
}

TEST(Execution, GraspMisalignedBy30DegreesSlipsAtFriction02) {
  // A cylinder squeezed off-centre: the closing line passes r sin(30 deg) from the axis,
  // so both contact normals are 30 deg off the closing axis, outside the friction cone
  // (atan(0.2 x 0.5) = 5.7 deg), and the object is squeezed out of the fingers.
  SimScene s = test::boxScene(kBox, 0.1);
  const double radius = 0.03, h = 0.12;
  s.objects[0].kind = "cylinder";
  s.objects[0].mesh = std::make_shared<TriangleMesh>(geometry::makeCylinder(radius, h, 96));
  const MassProperties mp = meshMassProperties(*s.objects[0].mesh, 0.1, "cylinder");
  s.objects[0].inertia_kg_m2 = mp.inertia_kg_m2;
  const auto g = test::pandaHand();
  PhysicsParams p;
  const double offset = radius * std::sin(30.0 * M_PI / 180.0);
  const Transform aligned = test::topGrasp(Eigen::Vector3d(0.5, 0, 0.10), 0.0);
  const Transform skewed = test::topGrasp(Eigen::Vector3d(0.5, offset, 0.10), 0.0);
  const ExecutionResult ra = executeGrasp(s, g, aligned, 0.08, p);
  const ExecutionResult rs = executeGrasp(s, g, skewed, 0.08, p);
  EXPECT_TRUE(ra.success) << toJson(ra).dump();
  EXPECT_FALSE(rs.success) << toJson(rs).dump();
  const AnalyticCheck ca = analyticGraspCheck(s, g, aligned, 0.08, p.fingerContactFriction());
  const AnalyticCheck cs = analyticGraspCheck(s, g, skewed, 0.08, p.fingerContactFriction());
  EXPECT_TRUE(ca.ok());
  EXPECT_FALSE(cs.normals_in_cone);
  EXPECT_NEAR(cs.angle_deg[0], 30.0, 2.0);
  // Misaligned by 3 deg, inside the 5.7 deg cone: holds.
  const Transform slight = test::topGrasp(Eigen::Vector3d(0.5, radius * std::sin(3.0 * M_PI / 180.0), 0.10), 0.0);
  const ExecutionResult rl = executeGrasp(s, g, slight, 0.08, p);
  EXPECT_TRUE(rl.success) << toJson(rl).dump();
  EXPECT_TRUE(analyticGraspCheck(s, g, slight, 0.08, p.fingerContactFriction()).ok());
}

TEST(Execution, BoxTurned30DegreesAboutTheApproachTurnsIntoTheGrip) {
  // The fingers meet two opposite vertical edges; the couple turns the box (friction 0.2
  // on the table) until its faces lie on the pads, and it is held at its 5 cm width. The
  // analytic check, which sees the initial contact, says the normals are outside the cone:
  // one of the cases where the two disagree (README).
  const SimScene s = test::boxScene(kBox, 0.1);
  const auto g = test::pandaHand();
  const Transform T = test::topGrasp(Eigen::Vector3d(0.5, 0, 0.10), 30.0 * M_PI / 180.0);
  const AnalyticCheck c = analyticGraspCheck(s, g, T, 0.08, PhysicsParams{}.fingerContactFriction());
  EXPECT_TRUE(c.contacts_on_target);
  EXPECT_FALSE(c.normals_in_cone);
  EXPECT_NEAR(c.angle_deg[0], 30.0, 1e-6);
  const ExecutionResult r = executeGrasp(s, g, T, 0.08, PhysicsParams{});
  EXPECT_TRUE(r.success) << toJson(r).dump();
  EXPECT_NEAR(r.final_opening_m, kBox.x(), 0.003);
}

TEST(Execution, SameInputSameBytes) {
  const SimScene s = test::boxScene(kBox, 0.1);
  const auto g = test::pandaHand();
  const Transform T = test::topGrasp(Eigen::Vector3d(0.5, 0.004, 0.10), 0.1);
  const std::string a = toJson(executeGrasp(s, g, T, 0.08, PhysicsParams{})).dump();
  const std::string b = toJson(executeGrasp(s, g, T, 0.08, PhysicsParams{})).dump();
  EXPECT_EQ(a, b);
}

TEST(Execution, HeavyObjectSlipsBeyondTheFrictionLimit) {
  // 10 N per finger at coefficient 0.1 carries 2 N: a 0.3 kg box (2.9 N) cannot be lifted.
  const SimScene s = test::boxScene(kBox, 0.3);
  const ExecutionResult r =
      executeGrasp(s, test::pandaHand(), test::topGrasp(Eigen::Vector3d(0.5, 0, 0.10), 0.0), 0.08, PhysicsParams{});
  EXPECT_FALSE(r.success) << toJson(r).dump();
}

TEST(Execution, HandInsideTheObjectIsACollision) {
  const SimScene s = test::boxScene(kBox, 0.1);
  const auto g = test::pandaHand();
  const Transform T = test::topGrasp(Eigen::Vector3d(0.5, 0, 0.10), 0.0);
  const AnalyticCheck c = analyticGraspCheck(s, g, T, 0.04, 0.1);  // pads at +-2 cm inside a 5 cm box
  EXPECT_FALSE(c.collision_free);
}

TEST(Execution, BadInputIsAnError) {
  const SimScene s = test::boxScene(kBox, 0.1);
  const auto g = test::pandaHand();
  const Transform T = test::topGrasp(Eigen::Vector3d(0.5, 0, 0.10), 0.0);
  EXPECT_THROW(executeGrasp(s, g, T, 0.0, PhysicsParams{}), UsageError);
  EXPECT_THROW(executeGrasp(s, g, T, 0.2, PhysicsParams{}), UsageError);
  PhysicsParams bad;
  bad.grip_force_n = -1;
  EXPECT_THROW(executeGrasp(s, g, T, 0.08, bad), UsageError);
  bad = PhysicsParams{};
  bad.object_friction = std::nan("");
  EXPECT_THROW(executeGrasp(s, g, T, 0.08, bad), UsageError);
  EXPECT_THROW(executeGrasp(SimScene{}, g, T, 0.08, PhysicsParams{}), UsageError);
  EXPECT_THROW(analyticGraspCheck(s, g, T, 0.08, -1.0), UsageError);
}

}  // namespace
}  // namespace probgrasp::sim
