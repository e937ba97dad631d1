// Brick skipping in the pose resolution (PoseTuning::brick_skipping, GripperSamples::bricks,
// PoseValueGrid::allOne): bricks partition the samples and bound them; allOne never claims
// a voxel that reads anything but 1; and the resolution with skipping gives the exhaustive
// search's winner, sum (bit for bit) and minimum on scenes with free space, unknown space
// and a truncation band.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "planner_test_scenes.hpp"
#include "pose_test_support.hpp"
#include "probgrasp/grasp/pose_resolution.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;
using namespace pose_test;
using grasp_test::analyticVolume;
using grasp_test::boxSdf;
using grasp_test::tableSdf;

namespace {

constexpr double kH = 0.00375;
const Eigen::AlignedBox3d kWorld(Eigen::Vector3d(-0.15, -0.15, 0.0), Eigen::Vector3d(0.15, 0.15, 0.3));
const Eigen::Vector3d kBoxCentre(0, 0, 0.05), kBoxHalf(0.02, 0.02, 0.03);

double sceneSdf(const Eigen::Vector3d& p) { return std::min(tableSdf(p, 0.02), boxSdf(p, kBoxCentre, kBoxHalf)); }

GripperModel panda() { return loadGripperByName("panda_hand", std::string(PROBGRASP_SOURCE_DIR) + "/configs"); }

}  // namespace

TEST(PoseBricks, BricksPartitionTheSamplesAndBoundThem) {
  for (const double opening : {0.08, 0.05, 0.0})
    for (const double spacing : {kH, 0.002, 0.011}) {
      const GripperSamples s = sampleGripper(panda(), opening, spacing);
      ASSERT_FALSE(s.bricks.empty());
      std::vector<int> seen(s.points_tcp.size(), 0);
      for (const auto& b : s.bricks) {
        ASSERT_LT(b.begin, b.end);
        ASSERT_LE(b.end, s.brick_points.size());
        for (std::uint32_t k = b.begin; k < b.end; ++k) {
          const std::uint32_t i = s.brick_points[k];
          ASSERT_LT(i, s.points_tcp.size());
          ++seen[i];
          EXPECT_TRUE(((s.points_tcp[i] - b.centre).cwiseAbs().array() <= b.half.array() + 1e-15).all());
          if (k > b.begin) EXPECT_LT(s.brick_points[k - 1], i);  // ascending within a brick
        }
        // A few spacings wide at most (4 lattice cells per axis; boxes may be rotated).
        EXPECT_LE(b.half.maxCoeff(), 4 * spacing * std::sqrt(3.0));
      }
      for (size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i], 1) << "point " << i;
    }
}

TEST(PoseBricks, AllOneNeverCoversAVoxelThatReadsOtherwise) {
  const auto vol = analyticVolume(kWorld, kH, 0.01125, sceneSdf);
  const Eigen::AlignedBox3d region(Eigen::Vector3d(-0.1, -0.1, 0.0), Eigen::Vector3d(0.1, 0.12, 0.2));
  const PoseValueGrid grid(*vol, region, PoseParams{});
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> u(0, 79), len(0, 6);
  int claimed = 0;
  for (int t = 0; t < 20000; ++t) {
    const Eigen::Vector3i lo(u(rng), u(rng), u(rng));
    const Eigen::Vector3i hi = lo + Eigen::Vector3i(len(rng), len(rng), len(rng));
    if (!grid.allOne(lo, hi)) continue;
    ++claimed;
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x)
          ASSERT_EQ(grid.value(Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5)), 1.0f) << x << " " << y << " " << z;
  }
  EXPECT_GT(claimed, 1000);  // free space above the table is summarized
  // Outside the copied region: never claimed (those voxels are read from the volume).
  EXPECT_FALSE(grid.allOne(Eigen::Vector3i(0, 0, 70), Eigen::Vector3i(2, 2, 79)));
  EXPECT_FALSE(grid.allOne(Eigen::Vector3i(-1, 40, 40), Eigen::Vector3i(2, 42, 42)));
}

// The approach sweep's skipping (BrickedSweep with never observed space free): a box that
// noneBlocking claims holds no observed voxel (W > 0) reading <= 0, checked voxel by voxel
// against the volume's weights; parts outside the volume are never observed; it claims
// never observed voxels that read 0 (which allOne cannot).
TEST(PoseBricks, NoneBlockingNeverCoversAnObservedVoxelReadingAtMostZero) {
  auto vol = analyticVolume(kWorld, kH, 0.01125, sceneSdf);
  for (int z = 0; z < 8; ++z)  // never observed voxels beside the box
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        const Eigen::Vector3i ijk(48 + x, 40 + y, 10 + z);
        const int32_t id = vol->blockId(Eigen::Vector3i(ijk.x() >> 3, ijk.y() >> 3, ijk.z() >> 3));
        if (id < 0) continue;
        const int off = fusion::voxelOffset(ijk.x() & 7, ijk.y() & 7, ijk.z() & 7);
        vol->channel(id, 0)[off] = 0.f;
        vol->channel(id, 1)[off] = 0.f;
      }
  const Eigen::AlignedBox3d region(Eigen::Vector3d(-0.1, -0.1, 0.0), Eigen::Vector3d(0.1, 0.12, 0.2));
  const PoseValueGrid grid(*vol, region, PoseParams{});
  const Eigen::Vector3i dims = vol->voxelDims();
  auto observed = [&](int x, int y, int z) {
    const Eigen::Vector3i ijk(x, y, z);
    if ((ijk.array() < 0).any() || (ijk.array() >= dims.array()).any()) return false;
    const int32_t id = vol->blockId(Eigen::Vector3i(x >> 3, y >> 3, z >> 3));
    return id >= 0 && vol->channel(id, 1)[fusion::voxelOffset(x & 7, y & 7, z & 7)] > 0.f;
  };
  std::mt19937 rng(6);
  std::uniform_int_distribution<int> u(-4, 83), len(0, 6);
  int claimed = 0, claimed_unknown_zero = 0;
  for (int t = 0; t < 20000; ++t) {
    const Eigen::Vector3i lo(u(rng), u(rng), u(rng));
    const Eigen::Vector3i hi = lo + Eigen::Vector3i(len(rng), len(rng), len(rng));
    if (!grid.noneBlocking(lo, hi)) continue;
    ++claimed;
    bool unknown_zero = false;
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const float v = grid.value(Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5));
          if (observed(x, y, z)) {
            ASSERT_GT(v, 0.0f) << x << " " << y << " " << z;
          } else if (v <= 0.0f) {
            unknown_zero = true;
          }
        }
    claimed_unknown_zero += unknown_zero;
  }
  EXPECT_GT(claimed, 1000);
  EXPECT_GT(claimed_unknown_zero, 10);
  // Wholly outside the volume: never observed; straddling the copied region's edge inside
  // the volume: not claimed.
  EXPECT_TRUE(grid.noneBlocking(Eigen::Vector3i(-9, -9, -9), Eigen::Vector3i(-1, 5, 5)));
  EXPECT_FALSE(grid.noneBlocking(Eigen::Vector3i(0, 0, 70), Eigen::Vector3i(2, 2, 79)));
}

TEST(PoseBricks, SkippingGivesTheExhaustiveWinner) {
  // Three scenes: narrow and wide truncation, and the table scene with a block of never
  // observed voxels beside the box (unknown reads 0 and must not be skipped).
  const auto narrow = analyticVolume(kWorld, kH, 0.01125, sceneSdf);
  const auto wide = analyticVolume(kWorld, kH, 0.05, sceneSdf);
  auto unknown = analyticVolume(kWorld, kH, 0.01125, sceneSdf);
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        const Eigen::Vector3i ijk(48 + x, 40 + y, 10 + z);  // about 3 cm beside the box
        const int32_t id = unknown->blockId(Eigen::Vector3i(ijk.x() >> 3, ijk.y() >> 3, ijk.z() >> 3));
        if (id < 0) continue;
        const int off = fusion::voxelOffset(ijk.x() & 7, ijk.y() & 7, ijk.z() & 7);
        unknown->channel(id, 0)[off] = 0.f;
        unknown->channel(id, 1)[off] = 0.f;
      }
  const GripperModel g = panda();
  const GripperSamples s = sampleGripper(g, 0.08, kH);
  PoseTuning off;
  off.brick_skipping = false;
  int found = 0, compared = 0;
  for (const fusion::TsdfVolume* vol : {narrow.get(), wide.get(), unknown.get()}) {
    const PoseValueGrid grid(*vol, kWorld, PoseParams{});
    for (double z : {0.024, 0.031, 0.052, 0.071, 0.079, 0.09})
      for (double yaw : {0.0, 0.3, 0.5, 0.9, 1.2})
        for (double half : {0.021, 0.03}) {
          const Eigen::Vector3d d(-std::sin(yaw), std::cos(yaw), 0), c(0.0013, 0.0021, z);
          const ResolvedPose ref = resolveOnce(*vol, s, c + half * d, c - half * d, PoseParams{}, exhaustive());
          const ResolvedPose on = resolveOnce(grid, s, c + half * d, c - half * d, PoseParams{});
          const ResolvedPose plain = resolveOnce(grid, s, c + half * d, c - half * d, PoseParams{}, off);
          for (const ResolvedPose* r : {&on, &plain}) {
            EXPECT_EQ(r->found, ref.found) << z << " " << yaw;
            EXPECT_EQ(r->sum_value, ref.sum_value) << z << " " << yaw;
            EXPECT_EQ(r->min_value, ref.min_value) << z << " " << yaw;
            EXPECT_EQ(r->approach_angle_rad, ref.approach_angle_rad) << z << " " << yaw;
          }
          found += ref.found;
          ++compared;
        }
  }
  EXPECT_GT(found, 20);
  EXPECT_LT(found, compared);  // some pairs collide
}
