// Alg 4 (eq 65-66) on a hand-built volume with the three rays of the thesis's Fig 35: a
// surface hit from outside (r1), from inside the unknown object (r2), and an occluder
// before the box (r3).
#include <cmath>
#include <limits>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include "probgrasp/explore/visibility.hpp"

using namespace probgrasp;
using namespace probgrasp::explore;

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// 1/16 m voxels: every sample position of the axis-parallel rays is exact in binary.
constexpr double kH = 0.0625;

using Ijk = std::tuple<int, int, int>;

// 32 x 8 x 32 voxels, x-z is the drawing plane of Fig 35, y only repeats it. Free space
// (mu = NaN) everywhere except: a box object occupying x in [12, 21), z in [0, 9), seen from
// the top left: positive band above (z = 9) and left of it (x = 11), negative band just
// inside (z = 8, x = 12), unknown inside and in the shadow to the right (x >= 21, z < 9);
// a measured t = 1 voxel at (14, *, 10); at y = 5 a thin occluder in the shadow
// (x = 28 positive, x = 27 negative).
fusion::TsdfVolume fig35Volume() {
  fusion::TsdfVolume vol(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d(2.0, 0.5, 2.0)), kH, 2 * kH,
                         {0.f, 0.f}, 1e9, /*dense=*/true);
  EXPECT_EQ(vol.voxelDims(), Eigen::Vector3i(32, 8, 32));
  auto set = [&](int x, int y, int z, float mu, float W) {
    vol.setVoxel({x, y, z}, fusion::VoxelValue{mu, W, 0.f, 0.f});
  };
  for (int z = 0; z < 32; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 32; ++x) {
        if (z < 9 && x >= 12)
          set(x, y, z, 0.f, 0.f);  // unknown: object interior and shadow
        else
          set(x, y, z, kNaN, 0.f);  // known free
      }
  for (int y = 0; y < 8; ++y) {
    for (int x = 11; x < 21; ++x) set(x, y, 9, 0.5f, 1.f);   // top: positive band
    for (int x = 12; x < 21; ++x) set(x, y, 8, -0.5f, 1.f);  // top: negative band
    for (int z = 0; z < 9; ++z) {
      set(11, y, z, 0.5f, 1.f);   // left: positive band
      set(12, y, z, -0.5f, 1.f);  // left: negative band
    }
    set(14, y, 10, 1.f, 3.f);  // t = 1 (a clamped traditional voxel): neither marked nor a surface
  }
  set(28, 5, 4, 0.5f, 1.f);
  set(27, 5, 4, -0.5f, 1.f);
  return vol;
}

// Voxel centres of x in [12, 21), all y, z in [0, 12).
Eigen::AlignedBox3d fig35Bbox() { return {Eigen::Vector3d(12 * kH, 0, 0), Eigen::Vector3d(21 * kH, 0.5, 12 * kH)}; }

std::set<Ijk> cast(const fusion::TsdfVolume& vol, const Eigen::Vector3d& origin_vox, const Eigen::Vector3d& dir,
                   int64_t* count_out = nullptr) {
  const GridGeometry grid = GridGeometry::of(vol);
  const BoxRegion region = boxRegion(grid, fig35Bbox());
  const auto ray = prepareRay(grid, region, origin_vox * kH, dir);
  std::set<Ijk> marked;
  if (!ray) return marked;
  std::vector<uint8_t> mask(static_cast<size_t>(region.voxelCount()), 0);
  double sum = 0;
  int64_t count = 0;
  castRay(VoxelClassGrid::of(vol), region, *ray, mask.data(), nullptr, sum, count);
  for (int64_t l = 0; l < region.voxelCount(); ++l)
    if (mask[static_cast<size_t>(l)]) {
      const Eigen::Vector3i g = region.global(l);
      marked.insert({g.x(), g.y(), g.z()});
    }
  EXPECT_EQ(count, static_cast<int64_t>(marked.size()));
  if (count_out) *count_out = count;
  return marked;
}
}  // namespace

TEST(Visibility, BoxRegionIsTheVoxelCentresInsideTheBbox) {
  const GridGeometry grid{Eigen::Vector3d::Zero(), kH, {32, 8, 32}};
  const BoxRegion r = boxRegion(grid, fig35Bbox());
  EXPECT_EQ(r.lo, Eigen::Vector3i(12, 0, 0));
  EXPECT_EQ(r.hi, Eigen::Vector3i(21, 8, 12));
  EXPECT_EQ(r.voxelCount(), 9 * 8 * 12);
  for (int64_t l : {int64_t(0), int64_t(17), r.voxelCount() - 1}) EXPECT_EQ(r.local(r.global(l)), l);
  // A box off the grid is clipped to it.
  EXPECT_EQ(boxRegion(grid, Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(0.1, 0.1, 0.1))).hi,
            Eigen::Vector3i(2, 2, 2));
}

TEST(Visibility, VoxelClasses) {
  EXPECT_EQ(voxelClass(kNaN, 0.f), 2);  // known free reads as t = +1
  EXPECT_EQ(voxelClass(0.3f, 0.f), 0);  // W = 0: unknown, whatever mu holds
  EXPECT_EQ(voxelClass(-0.3f, 2.f), -1);
  EXPECT_EQ(voxelClass(0.3f, 2.f), 1);
  EXPECT_EQ(voxelClass(1.0f, 2.f), 2);
  EXPECT_EQ(voxelClass(0.0f, 2.f), 0);
}

TEST(Visibility, Fig35R1SurfaceHitFromOutsideMarksOnlyThePositiveBandInTheBox) {
  const auto vol = fig35Volume();
  // Down the column x = 14, y = 3: free (not marked, also inside the box at z = 11),
  // t = 1 at z = 10 (not marked), positive band z = 9 (marked), negative z = 8: the end.
  EXPECT_EQ(cast(vol, {14.5, 3.5, 40}, {0, 0, -1}), (std::set<Ijk>{{14, 3, 9}}));
  // Down x = 11 (the left band, outside the box): positive voxels all the way, nothing marked.
  EXPECT_TRUE(cast(vol, {11.5, 3.5, 40}, {0, 0, -1}).empty());
}

TEST(Visibility, Fig35R2FromInsideTheObjectMarksUnknownAndNegativeVoxels) {
  const auto vol = fig35Volume();
  // From +x along -x at z = 4: unknown shadow (outside the box), the unknown interior
  // x = 20..13 and the negative band x = 12 (all marked), then the -/+ change at x = 11.
  std::set<Ijk> expected;
  for (int x = 12; x <= 20; ++x) expected.insert({x, 2, 4});
  EXPECT_EQ(cast(vol, {40, 2.5, 4.5}, {-1, 0, 0}), expected);
}

TEST(Visibility, Fig35R3OccluderBeforeTheBoxMarksNothing) {
  const auto vol = fig35Volume();
  EXPECT_TRUE(cast(vol, {40, 5.5, 4.5}, {-1, 0, 0}).empty());
  // The same ray one row further (no occluder) sees the nine voxels r2 sees.
  EXPECT_EQ(cast(vol, {40, 6.5, 4.5}, {-1, 0, 0}).size(), 9u);
}

TEST(Visibility, RaysMissingTheBoxArePreparedAsNothing) {
  const auto vol = fig35Volume();
  const GridGeometry grid = GridGeometry::of(vol);
  const BoxRegion region = boxRegion(grid, fig35Bbox());
  EXPECT_FALSE(prepareRay(grid, region, Eigen::Vector3d(5 * kH, 3.5 * kH, 40 * kH), {0, 0, -1}));  // beside the box
  EXPECT_FALSE(
      prepareRay(grid, region, Eigen::Vector3d(14.5 * kH, 3.5 * kH, 40 * kH), {0, 0, 1}));  // box behind the camera
  // A ray from inside the volume starts at the focal point (d >= 0), not at the volume face.
  const auto inside = prepareRay(grid, region, Eigen::Vector3d(14.5 * kH, 3.5 * kH, 20 * kH), {0, 0, -1});
  ASSERT_TRUE(inside);
  EXPECT_FLOAT_EQ(inside->start.z(), 20.f);
  EXPECT_EQ(inside->steps, 21);  // z = 20 .. 0: the region's exit is its bottom face
}

TEST(Visibility, EachVoxelCountsOncePerCandidateAndUnallocatedBlocksAreUnknown) {
  // A sparse volume with no block allocated: everything unknown, nothing ends a ray.
  fusion::TsdfVolume vol(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d(2.0, 0.5, 2.0)), kH, 2 * kH,
                         {0.f, 0.f}, 1e9, /*dense=*/false);
  ASSERT_EQ(vol.blockCount(), 0u);
  const GridGeometry grid = GridGeometry::of(vol);
  const BoxRegion region = boxRegion(grid, fig35Bbox());
  std::vector<float> value(static_cast<size_t>(region.voxelCount()), 0.25f);
  std::vector<uint8_t> mask(value.size(), 0);
  double sum = 0;
  int64_t count = 0;
  const auto ray = prepareRay(grid, region, Eigen::Vector3d(14.5 * kH, 3.5 * kH, 40 * kH), {0, 0, -1});
  ASSERT_TRUE(ray);
  const VoxelClassGrid classes = VoxelClassGrid::of(vol);
  castRay(classes, region, *ray, mask.data(), value.data(), sum, count);
  EXPECT_EQ(count, 12);  // z = 11 .. 0 of the column
  EXPECT_DOUBLE_EQ(sum, 12 * 0.25);
  castRay(classes, region, *ray, mask.data(), value.data(), sum, count);  // the same voxels again
  EXPECT_EQ(count, 12);
  EXPECT_DOUBLE_EQ(sum, 12 * 0.25);
}

TEST(Visibility, AClassGridOfTheRaysHullMarksWhatTheWholeGridMarks) {
  const auto vol = fig35Volume();
  const GridGeometry grid = GridGeometry::of(vol);
  const BoxRegion region = boxRegion(grid, fig35Bbox());
  std::vector<PreparedRay> rays;
  for (double y : {2.5, 5.5, 6.5})
    if (auto r = prepareRay(grid, region, Eigen::Vector3d(40, y, 4.5) * kH, {-1, 0, 0})) rays.push_back(*r);
  if (auto r = prepareRay(grid, region, Eigen::Vector3d(14.5, 3.5, 40) * kH, {0, 0, -1})) rays.push_back(*r);
  ASSERT_EQ(rays.size(), 4u);
  const BoxRegion hull = rayHull(grid, rays, region);
  EXPECT_LT(VoxelClassGrid::of(vol, hull).cls.size(), VoxelClassGrid::of(vol).cls.size());
  auto marks = [&](const VoxelClassGrid& g) {
    std::vector<uint8_t> mask(static_cast<size_t>(region.voxelCount()), 0);
    double sum = 0;
    int64_t count = 0;
    for (const auto& r : rays) castRay(g, region, r, mask.data(), nullptr, sum, count);
    EXPECT_EQ(count, 9 + 9 + 1);  // r2, the unoccluded row, r1; r3 marks nothing
    return mask;
  };
  EXPECT_EQ(marks(VoxelClassGrid::of(vol, hull)), marks(VoxelClassGrid::of(vol)));
}
