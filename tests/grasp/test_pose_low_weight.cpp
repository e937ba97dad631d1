// Low-weight measurements in the eq 108 check (PoseParams::min_weight): a measured voxel
// whose weight is below min_weight is read like a known-free one, so near-zero-information
// in-band measurements (the D435 model's grazing-incidence pixels, sigma of centimetres)
// do not block poses, while never-observed (unknown) space still does. min_weight = 0 is
// the literal eq 108.
#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "planner_test_scenes.hpp"
#include "pose_test_support.hpp"
#include "probgrasp/grasp/pose_resolution.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;
using namespace pose_test;

namespace {

constexpr double kH = 0.00375, kXi = 0.01125;
const Eigen::AlignedBox3d kWorld(Eigen::Vector3d(-0.15, -0.15, 0.0), Eigen::Vector3d(0.15, 0.15, 0.3));
const Eigen::Vector3d kBoxCentre(0, 0, 0.05), kBoxHalf(0.02, 0.02, 0.03);
// The space above the box, where the top approach's palm and fingers go.
const Eigen::AlignedBox3d kAbove(Eigen::Vector3d(-0.06, -0.1, 0.1), Eigen::Vector3d(0.06, 0.1, 0.3));

double sceneSdf(const Eigen::Vector3d& p) {
  return std::min(grasp_test::tableSdf(p, 0.02), grasp_test::boxSdf(p, kBoxCentre, kBoxHalf));
}

// Every voxel measured with W = 10, then `region` overwritten with `value`.
std::unique_ptr<fusion::TsdfVolume> sceneWith(const Eigen::AlignedBox3d& region, const fusion::VoxelValue& value) {
  auto vol = grasp_test::analyticVolume(kWorld, kH, kXi, sceneSdf, 10.f);
  const Eigen::Vector3i n = vol->voxelDims();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        if (region.contains(vol->voxelCenter({i, j, k}))) vol->setVoxel({i, j, k}, value);
  return vol;
}

struct Outcome {
  ResolvedPose pose;
  ResolvedPose grid_pose;  // through PoseValueGrid: must agree
};

Outcome resolve(const fusion::TsdfVolume& vol, double min_weight) {
  const GripperModel g = loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs");
  const GripperSamples s = sampleGripper(g, 0.08, kH);
  PoseParams pp;
  pp.min_weight = min_weight;
  const Eigen::Vector3d p1(0, 0.02, 0.07), p2(0, -0.02, 0.07);
  const PoseValueGrid grid(vol, kWorld, pp);
  return {resolveOnce(vol, s, p1, p2, pp, exhaustive()), resolveOnce(grid, s, p1, p2, pp, exhaustive())};
}

void expectSame(const ResolvedPose& a, const ResolvedPose& b) {
  EXPECT_EQ(a.found, b.found);
  EXPECT_EQ(a.poses_free, b.poses_free);
  EXPECT_EQ(a.min_value, b.min_value);
  EXPECT_EQ(a.sum_value, b.sum_value);
  EXPECT_EQ(a.approach_angle_rad, b.approach_angle_rad);
}

}  // namespace

TEST(PoseLowWeight, PhantomsBlockOnlyInTheLiteralRule) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto free_above = sceneWith(kAbove, fusion::VoxelValue{nan, 0.f, 0.f, 0.f});
  const auto phantoms = sceneWith(kAbove, fusion::VoxelValue{-0.5f, 0.01f, 0.f, 0.f});
  const Outcome reference = resolve(*free_above, 0.0);
  ASSERT_TRUE(reference.pose.found);
  EXPECT_NEAR(reference.pose.approach_angle_rad, M_PI / 2, 1e-9);  // straight down over the box
  expectSame(reference.pose, reference.grid_pose);

  // Literal eq 108: the phantoms (mu < 0) above the box block the top approaches.
  const Outcome literal = resolve(*phantoms, 0.0);
  EXPECT_LT(literal.pose.poses_free, reference.pose.poses_free);
  expectSame(literal.pose, literal.grid_pose);
  // Below min_weight they read as known-free: the same answer as the free volume, exactly.
  const Outcome gated = resolve(*phantoms, 3.0);
  expectSame(gated.pose, reference.pose);
  expectSame(gated.grid_pose, reference.pose);
  // The gate is strict: at W = min_weight the measurement counts again.
  const Outcome at_gate = resolve(*phantoms, 0.01);
  expectSame(at_gate.pose, literal.pose);
}

TEST(PoseLowWeight, WellMeasuredAndUnknownSpaceStillBlock) {
  // Negative voxels with W above the gate are the reconstruction: they block.
  const auto solid = sceneWith(kAbove, fusion::VoxelValue{-0.5f, 5.f, 0.f, 0.f});
  const Outcome free_ref = resolve(*sceneWith(kAbove, fusion::VoxelValue{1.f, 10.f, 0.f, 0.f}), 0.0);
  const Outcome s = resolve(*solid, 3.0);
  EXPECT_LT(s.pose.poses_free, free_ref.pose.poses_free);
  expectSame(s.pose, s.grid_pose);
  // Never observed (W = 0, mu finite): unknown counts as occupied whatever the gate.
  const auto unknown = sceneWith(kAbove, fusion::VoxelValue{0.f, 0.f, 0.f, 0.f});
  const Outcome u0 = resolve(*unknown, 0.0), u3 = resolve(*unknown, 3.0);
  EXPECT_LT(u3.pose.poses_free, free_ref.pose.poses_free);
  expectSame(u0.pose, u3.pose);
  expectSame(u3.pose, u3.grid_pose);
}

namespace {

// A 1-voxel-thick plate (a shelf) over the box at z = 0.121875 m, seen twice: its truncation
// band |z - zp| < xi holds mu = (|z - zp| - h/2) / xi with W = 2, below the gate of 3.
// Issue 14 defect 3: a real surface seen once or twice must block.
std::unique_ptr<fusion::TsdfVolume> thinPlateSeenTwice() {
  auto vol = grasp_test::analyticVolume(kWorld, kH, kXi, sceneSdf, 10.f);
  const Eigen::Vector3i n = vol->voxelDims();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const Eigen::Vector3d c = vol->voxelCenter({i, j, k});
        const double dz = std::abs(c.z() - 0.121875);  // centred on a voxel row
        if (dz >= kXi || std::abs(c.x()) > 0.1 || std::abs(c.y()) > 0.12) continue;
        vol->setVoxel({i, j, k}, fusion::VoxelValue{static_cast<float>(std::clamp((dz - kH / 2) / kXi, -1.0, 1.0)), 2.f,
                                                    0.f, 0.f});
      }
  return vol;
}

Outcome resolveWith(const fusion::TsdfVolume& vol, PoseParams::LowWeightRule rule) {
  const GripperModel g = loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs");
  const GripperSamples s = sampleGripper(g, 0.08, kH);
  PoseParams pp;
  pp.min_weight = 3.0;
  pp.low_weight = rule;
  const Eigen::Vector3d p1(0, 0.02, 0.07), p2(0, -0.02, 0.07);
  const PoseValueGrid grid(vol, kWorld, pp);
  return {resolveOnce(vol, s, p1, p2, pp, exhaustive()), resolveOnce(grid, s, p1, p2, pp, exhaustive())};
}

}  // namespace

TEST(PoseLowWeight, ThinPlateSeenTwiceBlocksUnlessTheRuleIsFree) {
  using Rule = PoseParams::LowWeightRule;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto free_above = sceneWith(kAbove, fusion::VoxelValue{nan, 0.f, 0.f, 0.f});
  const auto plate = thinPlateSeenTwice();
  const Outcome open = resolveWith(*free_above, Rule::Probability);
  ASSERT_TRUE(open.pose.found);
  // The old rule: the plate reads free and the top approach passes through it.
  const Outcome old_rule = resolveWith(*plate, Rule::Free);
  EXPECT_NEAR(old_rule.pose.approach_angle_rad, M_PI / 2, 1e-9);
  // Mean sign and probability: the plate's negative voxels block the approaches through it
  // (every pose whose palm reaches z = 0.12 m: the steep ones).
  for (Rule r : {Rule::MeanSign, Rule::Probability}) {
    const Outcome o = resolveWith(*plate, r);
    expectSame(o.pose, o.grid_pose);
    EXPECT_LT(o.pose.poses_free, old_rule.pose.poses_free) << static_cast<int>(r);
    if (o.pose.found) EXPECT_GT(std::abs(o.pose.approach_angle_rad - M_PI / 2), 0.5) << static_cast<int>(r);
  }
}

TEST(PoseLowWeight, ProbabilityRuleLetsGrazingPhantomsThrough) {
  using Rule = PoseParams::LowWeightRule;
  // The D435 grazing phantoms: W = 0.01, any sign. P(occupied) = Phi(0.5 * 0.1) = 0.52 < 0.55.
  const auto phantoms = sceneWith(kAbove, fusion::VoxelValue{-0.5f, 0.01f, 0.f, 0.f});
  const auto free_above = sceneWith(kAbove, fusion::VoxelValue{std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f, 0.f});
  const Outcome reference = resolveWith(*free_above, Rule::Free);
  const Outcome prob = resolveWith(*phantoms, Rule::Probability);
  expectSame(prob.pose, reference.pose);
  expectSame(prob.grid_pose, reference.pose);
  // Mean sign blocks them (the price of that rule on noisy recordings).
  const Outcome mean = resolveWith(*phantoms, Rule::MeanSign);
  EXPECT_LT(mean.pose.poses_free, reference.pose.poses_free);
  expectSame(mean.pose, mean.grid_pose);
}
