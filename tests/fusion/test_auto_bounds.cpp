// fusion::autoBounds: robust per-axis quantiles, so a few flying pixels do not set the box.
#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/sequence.hpp"
#include "probgrasp/fusion/fusion.hpp"

using namespace probgrasp;

namespace {
// A camera 0.5 m above a plane (z = 0) looking down; depth 0.5 m everywhere, except
// `outliers` pixels per frame set to 1.9 m (points 1.4 m below the plane).
InMemorySequence planeSequence(int outliers) {
  Intrinsics k;
  k.width = 100;
  k.height = 80;
  k.fx = k.fy = 100;
  k.cx = 49.5;
  k.cy = 39.5;
  std::vector<DepthFrame> frames;
  for (int i = 0; i < 3; ++i) {
    DepthFrame f;
    f.index = i;
    f.depth = DepthImage(k.width, k.height, 0.5f);
    for (int j = 0; j < outliers; ++j) f.depth(7 * j % k.width, (13 * j + i) % k.height) = 1.9f;
    f.T_W_C = Transform::Identity();
    f.T_W_C.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();  // optical axis along -z
    f.T_W_C.translation() = Eigen::Vector3d(0, 0, 0.5);
    frames.push_back(f);
  }
  SequenceMetadata meta;
  meta.spec = "test:plane";
  return InMemorySequence(meta, k, std::move(frames));
}
}  // namespace

TEST(AutoBounds, FlyingPixelsDoNotSetTheBox) {
  fusion::FusionParams p;
  p.voxel_size_m = 0.002;
  p.truncation_m = 0.006;
  // 0.2 % of the pixels 1.4 m below the plane: below the 0.5 % quantile.
  const auto box = fusion::autoBounds(planeSequence(16), p);
  const double pad = p.truncation_m + p.voxel_size_m;
  EXPECT_NEAR(box.min().z(), -pad, 1e-6);
  EXPECT_NEAR(box.max().z(), pad, 1e-6);
  // x spans the footprint (0.5 m * 49.5 / 100 = +-0.2475 m), grown by 5 % of the
  // quantile extent plus the pad; the quantile trims at most 0.5 % of a uniform spread.
  EXPECT_NEAR(box.max().x(), 0.2475 * 1.1 + pad, 0.01);
  EXPECT_NEAR(box.min().x(), -(0.2475 * 1.1 + pad), 0.01);
}

TEST(AutoBounds, MajorityGeometryIsKept) {
  // 20 % of the pixels at 1.9 m are real geometry, not outliers: the box reaches them.
  fusion::FusionParams p;
  const auto box = fusion::autoBounds(planeSequence(1600), p);
  EXPECT_LT(box.min().z(), -1.4);
}

TEST(AutoBounds, NoValidDepthIsADataError) {
  fusion::FusionParams p;
  p.max_depth_m = 0.1;
  EXPECT_THROW(fusion::autoBounds(planeSequence(0), p), DataError);
}
