// fuseSequence with refine_poses = icp on a sequence whose reported poses drift (4 mm and
// 0.5 deg at the last frame, zero at the first): the reconstruction must lie closer to the
// true surface than the one fused from the reported poses, and the per-frame corrections
// must be reported.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "test_pose_refinement_scene.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kFrames = 10;

InMemorySequence driftingSequence(const scenes::Tabletop& scene) {
  const Intrinsics k = scenes::tabletopIntrinsics();
  std::vector<DepthFrame> frames;
  for (int i = 0; i < kFrames; ++i) {
    const Transform truth = scenes::tabletopView(i);
    DepthFrame f = scenes::makeFrame(k, truth, scene, i);
    const double s = double(i) / (kFrames - 1);
    f.T_W_C = scenes::perturb(truth, 0.004 * s * Eigen::Vector3d(1, 1, 0.5).normalized(), Eigen::Vector3d(1, -1, 2),
                              0.5 * s * kDeg);
    frames.push_back(std::move(f));
  }
  SequenceMetadata meta;
  meta.spec = "test:drifting-tabletop";
  return InMemorySequence(meta, k, std::move(frames));
}

struct Score {
  double mean_m = 0, p90_m = 0;
  size_t points = 0;
};

Score score(const std::vector<SurfacePoint>& pts, const scenes::Tabletop& scene) {
  std::vector<double> d;
  for (const auto& p : pts) d.push_back(scene.distance(p.position.cast<double>()));
  Score s;
  s.points = d.size();
  if (d.empty()) return s;
  for (double x : d) s.mean_m += x / d.size();
  std::sort(d.begin(), d.end());
  s.p90_m = d[d.size() * 9 / 10];
  return s;
}

}  // namespace

TEST(FusionWithIcp, DriftingPosesReconstructCloserToTheTruth) {
  const scenes::Tabletop scene;
  const InMemorySequence seq = driftingSequence(scene);
  static const sensor::ConstantModel noise(0.0005);
  FusionParams p;
  p.variant = Variant::Traditional;
  p.voxel_size_m = 0.001;
  p.truncation_m = 0.004;
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.14, -0.14, -0.01), Eigen::Vector3d(0.14, 0.14, 0.05));
  p.allocation = "sparse";

  const FusionResult plain = fuseSequence(seq, p, noise);
  EXPECT_TRUE(plain.pose_corrections.empty());
  p.refine_poses = PoseRefinement::Icp;
  const FusionResult icp = fuseSequence(seq, p, noise);
  ASSERT_EQ(icp.pose_corrections.size(), size_t(kFrames));

  const Score a = score(plain.integrator->extractSurface({}), scene);
  const Score b = score(icp.integrator->extractSurface({}), scene);
  ASSERT_GT(a.points, 1000u);
  ASSERT_GT(b.points, 1000u);
  EXPECT_LT(b.mean_m, 0.5 * a.mean_m) << "mean distance without " << a.mean_m << " with ICP " << b.mean_m;
  EXPECT_LT(b.p90_m, a.p90_m);
  // The reported correction follows the drift at the last frame (4 mm, 0.5 deg).
  const FrameCorrection& last = icp.pose_corrections.back();
  EXPECT_TRUE(last.refined) << last.status;
  EXPECT_NEAR(last.translation_m, 0.004, 0.0007);
  EXPECT_NEAR(last.rotation_rad, 0.5 * kDeg, 0.15 * kDeg);
  for (size_t i = 1; i < icp.pose_corrections.size(); ++i) EXPECT_TRUE(icp.pose_corrections[i].refined) << i;
}
