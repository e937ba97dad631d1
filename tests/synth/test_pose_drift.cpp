// Systematic pose errors of synth:bin (pose_drift.hpp): zero at the first frame, the full
// magnitude at the last and never more, a smooth profile, determinism by seed, spec keys
// and unchanged canonical specs / recordings when they are absent.
#include <cmath>

#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/synth/bin_scene.hpp"
#include "probgrasp/synth/pose_drift.hpp"

using namespace probgrasp;
using namespace probgrasp::synth;

namespace {

constexpr double kDeg = M_PI / 180.0;

double angle(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle(); }

PoseDriftParams drift(std::uint64_t seed = 3) {
  PoseDriftParams p;
  p.max_translation_m = 0.004;
  p.max_rotation_rad = 0.5 * kDeg;
  p.seed = seed;
  return p;
}

}  // namespace

TEST(PoseDrift, ZeroAtTheFirstFrameFullAtTheLastBoundedBetween) {
  const PoseDriftParams p = drift();
  const size_t n = 16;
  const PoseError e0 = poseDrift(p, 0, n);
  EXPECT_EQ(e0.translation_m.norm(), 0.0);
  EXPECT_EQ(angle(e0.rotation), 0.0);
  const PoseError last = poseDrift(p, n - 1, n);
  EXPECT_NEAR(last.translation_m.norm(), 0.004, 1e-15);
  EXPECT_NEAR(angle(last.rotation), 0.5 * kDeg, 1e-12);
  double prev_t = 0, prev_r = 0;
  for (size_t i = 1; i < n; ++i) {
    const PoseError e = poseDrift(p, i, n);
    const double s = double(i) / (n - 1), w = s * s * (3 - 2 * s);  // smoothstep, by hand
    EXPECT_NEAR(e.translation_m.norm(), 0.004 * w, 1e-15) << i;
    EXPECT_NEAR(angle(e.rotation), 0.5 * kDeg * w, 1e-12) << i;
    EXPECT_LE(e.translation_m.norm(), 0.004 + 1e-15);
    EXPECT_GT(e.translation_m.norm(), prev_t);  // grows along the trajectory
    EXPECT_GT(angle(e.rotation), prev_r);
    // Smooth: no step larger than the smoothstep's steepest rate (1.5 / (n-1)) allows, plus
    // the turn of the direction (< 90 deg over the trajectory).
    const PoseError ep = poseDrift(p, i - 1, n);
    EXPECT_LT((e.translation_m - ep.translation_m).norm(), 0.004 * (1.5 + M_PI / 2) / (n - 1)) << i;
    prev_t = e.translation_m.norm();
    prev_r = angle(e.rotation);
  }
}

TEST(PoseDrift, AppliedAboutTheCameraCentreInTheWorldFrame) {
  const PoseDriftParams p = drift();
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.1, -0.2, 0.5);
  const PoseError e = poseDrift(p, 9, 10);
  const Transform R = applyPoseError(T, e);
  EXPECT_NEAR((R.translation() - T.translation()).norm(), 0.004, 1e-15);
  EXPECT_NEAR(angle(R.linear() * T.linear().transpose()), 0.5 * kDeg, 1e-12);
  const std::vector<Transform> poses = driftPoses({T, T, T}, p);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_TRUE(poses[0].isApprox(T, 0.0));
  EXPECT_NEAR((poses[2].translation() - T.translation()).norm(), 0.004, 1e-15);
}

TEST(PoseDrift, DeterministicBySeedAndOffWhenZero) {
  const PoseError a = poseDrift(drift(3), 5, 10), b = poseDrift(drift(3), 5, 10), c = poseDrift(drift(4), 5, 10);
  EXPECT_EQ(a.translation_m, b.translation_m);
  EXPECT_EQ(a.rotation, b.rotation);
  EXPECT_GT((a.translation_m - c.translation_m).norm(), 1e-4);
  PoseDriftParams off;
  EXPECT_FALSE(off.enabled());
  EXPECT_EQ(poseDrift(off, 5, 10).translation_m.norm(), 0.0);
  EXPECT_EQ(poseDrift(drift(), 0, 1).translation_m.norm(), 0.0);  // a single frame never drifts
}

TEST(PoseDrift, SpecKeysAndCanonicalNames) {
  // Existing specs keep their canonical spec (and so their cache entry).
  const BinSceneParams plain = binParamsFromSpec(io::parseDatasetSpec("synth:bin?fill=low&material=glossy"));
  EXPECT_EQ(canonicalBinSpec(plain),
            "synth:bin?fill=low&material=glossy&resolution=half&seed=1&sensor=ensenso&settle=bullet&views=10");
  const BinSceneParams zero =
      binParamsFromSpec(io::parseDatasetSpec("synth:bin?fill=low&material=glossy&pose_error_mm=0&pose_error_deg=0"));
  EXPECT_EQ(canonicalBinSpec(zero), canonicalBinSpec(plain));
  const BinSceneParams d =
      binParamsFromSpec(io::parseDatasetSpec("synth:bin?fill=low&material=glossy&pose_error_mm=4&pose_error_deg=0.5"));
  EXPECT_DOUBLE_EQ(d.pose_error_mm, 4.0);
  EXPECT_DOUBLE_EQ(d.pose_error_deg, 0.5);
  EXPECT_EQ(canonicalBinSpec(d),
            "synth:bin?fill=low&material=glossy&pose_error_deg=0.5&pose_error_mm=4&resolution=half"
            "&seed=1&sensor=ensenso&settle=bullet&views=10");
  EXPECT_THROW(binParamsFromSpec(io::parseDatasetSpec("synth:bin?pose_error_mm=-1")), UsageError);
  EXPECT_THROW(binParamsFromSpec(io::parseDatasetSpec("synth:bin?pose_error_deg=200")), UsageError);
  EXPECT_THROW(binParamsFromSpec(io::parseDatasetSpec("synth:bin?pose_error_mm=abc")), UsageError);
}

TEST(PoseDrift, NoisyRecordingReportsDriftedPosesGroundTruthStaysExact) {
  BinSceneParams p;
  p.fill = Fill::Low;
  p.views = 3;
  const io::RobiSceneData exact = generateBinScene(p);
  p.pose_error_mm = 4;
  p.pose_error_deg = 0.5;
  const io::RobiSceneData drifted = generateBinScene(p);
  ASSERT_EQ(drifted.frames.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    // Same images (rendered from the true poses), same objects, exact GT poses.
    EXPECT_EQ(drifted.frames[i].depth.pixels(), exact.frames[i].depth.pixels()) << i;
    EXPECT_TRUE(drifted.gt_frames[i].T_W_C.isApprox(exact.gt_frames[i].T_W_C, 0.0)) << i;
    const double dt = (drifted.frames[i].T_W_C.translation() - exact.frames[i].T_W_C.translation()).norm();
    const double dr = angle(drifted.frames[i].T_W_C.linear() * exact.frames[i].T_W_C.linear().transpose());
    if (i == 0) {
      EXPECT_EQ(dt, 0.0);
      EXPECT_EQ(dr, 0.0);
    }
    if (i == 2) {
      EXPECT_NEAR(dt, 0.004, 1e-12);
      EXPECT_NEAR(dr, 0.5 * kDeg, 1e-9);
    }
  }
  ASSERT_EQ(drifted.scene.objects.size(), exact.scene.objects.size());
  for (size_t j = 0; j < exact.scene.objects.size(); ++j)
    EXPECT_TRUE(drifted.scene.objects[j].T_W_O.isApprox(exact.scene.objects[j].T_W_O, 0.0));
}
