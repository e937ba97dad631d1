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

// A wedge: a 4 cm high prism whose two faces across the closing axis (world x) lean
// `inclination_deg` from the vertical (2 cm wide at the top, wider below), 6 cm deep,
// 0.1 kg. Squeezed at mid-height by vertical pads, both contact normals are the
// inclination off the closing axis, and the wedge cannot turn into the grip (it stands on
// its base). Lifted, each contact needs f cos a - N sin a > 0: it slips when tan a > mu.
const Transform kMidHeightGrasp = test::topGrasp(Eigen::Vector3d(0.5, 0, 0.02), 0.0);

TEST(Execution, GraspMisalignedBy30DegreesSlipsAtFriction02) {
  // Coefficient 0.2 at the fingers (an 11.3 deg cone): normals 30 deg off the closing
  // axis slip; the aligned grasp (a 0-deg wedge, a box) holds.
  const auto g = test::pandaHand();
  PhysicsParams p;
  p.friction_combine = FrictionCombine::Pair;
  p.finger_pair_friction = 0.2;
  const SimScene aligned = test::wedgeScene(0.0), skewed = test::wedgeScene(30.0);
  const ExecutionResult ra = executeGrasp(aligned, g, kMidHeightGrasp, 0.08, p);
  const ExecutionResult rs = executeGrasp(skewed, g, kMidHeightGrasp, 0.08, p);
  EXPECT_TRUE(ra.success) << toJson(ra).dump();
  EXPECT_FALSE(rs.success) << toJson(rs).dump();
  const AnalyticCheck ca = analyticGraspCheck(aligned, g, kMidHeightGrasp, 0.08, p.fingerContactFriction());
  const AnalyticCheck cs = analyticGraspCheck(skewed, g, kMidHeightGrasp, 0.08, p.fingerContactFriction());
  EXPECT_TRUE(ca.ok()) << toJson(ca).dump();
  EXPECT_TRUE(cs.contacts_on_target);
  EXPECT_FALSE(cs.normals_in_cone);
  EXPECT_NEAR(cs.angle_deg[0], 30.0, 0.1);
}

TEST(Execution, LiftLimitIsTwiceGripForceTimesCoefficient) {
  // Two fingers at 10 N and coefficient mu carry 2 x 10 N x mu: m_max = 20 mu / g.
  // mu = 0.1 (the product): 0.204 kg; 0.2: 0.408 kg; 0.466 (the planner's 25 deg, the
  // default): 0.951 kg. 15 % below holds, 15 % above slips.
  const auto g = test::pandaHand();
  const Transform T = test::topGrasp(Eigen::Vector3d(0.5, 0, 0.10), 0.0);
  for (const double mu : {0.1, 0.2, std::tan(25.0 * M_PI / 180.0)}) {
    PhysicsParams p;
    p.finger_pair_friction = mu;
    const double m_max = 2 * p.grip_force_n * mu / p.gravity_m_s2;
    const ExecutionResult below = executeGrasp(test::boxScene(kBox, 0.85 * m_max), g, T, 0.08, p);
    const ExecutionResult above = executeGrasp(test::boxScene(kBox, 1.15 * m_max), g, T, 0.08, p);
    EXPECT_TRUE(below.success) << "mu " << mu << " " << toJson(below).dump();
    EXPECT_FALSE(above.success) << "mu " << mu << " " << toJson(above).dump();
  }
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
  // 10 N per finger at the product 0.1 carries 2 N: a 0.3 kg box (2.9 N) cannot be lifted;
  // at the planner's 0.466 (9.3 N) it can.
  const SimScene s = test::boxScene(kBox, 0.3);
  const Transform T = test::topGrasp(Eigen::Vector3d(0.5, 0, 0.10), 0.0);
  PhysicsParams product;
  product.friction_combine = FrictionCombine::Product;
  const ExecutionResult r = executeGrasp(s, test::pandaHand(), T, 0.08, product);
  EXPECT_FALSE(r.success) << toJson(r).dump();
  const ExecutionResult rp = executeGrasp(s, test::pandaHand(), T, 0.08, PhysicsParams{});
  EXPECT_TRUE(rp.success) << toJson(rp).dump();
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
