// Frame-to-model tracking (issue 18) and the TUM trajectory errors: ATE / RPE against
// hand-computed cases; tracking a smooth orbit over the analytic tabletop without poses,
// lost-tracking on an empty frame, and the refinement of perturbed reported poses.
#include <cmath>
#include <functional>
#include <optional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/tracking.hpp"
#include "probgrasp/fusion/trajectory_error.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "test_pose_refinement_scene.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;

namespace {

Transform at(double x, double y, double z, double yaw = 0) {
  Transform t = Transform::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

TEST(TrajectoryError, ZeroForARigidlyMovedCopy) {
  std::vector<Transform> gt = {at(0, 0, 0), at(1, 0, 0, 0.2), at(1, 1, 0, 0.4), at(0, 1, 0.5, 0.1)};
  const Transform S = at(0.3, -2, 1, 1.2);
  std::vector<Transform> est;
  for (const auto& q : gt) est.push_back(S * q);
  const TrajectoryError e = trajectoryError(gt, est);
  EXPECT_LT(e.ate_rmse_m, 1e-12);
  EXPECT_LT(e.rpe_translation_rmse_m, 1e-12);
  EXPECT_LT(e.rpe_rotation_rmse_rad, 1e-12);
  EXPECT_LT((e.alignment.matrix() - S.inverse().matrix()).norm(), 1e-9);
}

TEST(TrajectoryError, HandComputedTranslationCase) {
  // Ground truth on the x axis at 1 m steps; the estimate zig-zags +-0.1 m in y with the
  // same centroid and no x-y covariance, so the alignment is the identity (up to rotations
  // about the x axis, which keep every distance): ATE = 0.1 m. RPE (delta 1): the relative
  // motions differ by (0, -0.2, 0), 0, (0, 0.2, 0): sqrt(0.08 / 3).
  std::vector<Transform> gt = {at(0, 0, 0), at(1, 0, 0), at(2, 0, 0), at(3, 0, 0)};
  std::vector<Transform> est = {at(0, 0.1, 0), at(1, -0.1, 0), at(2, -0.1, 0), at(3, 0.1, 0)};
  const TrajectoryError e = trajectoryError(gt, est);
  EXPECT_NEAR(e.ate_rmse_m, 0.1, 1e-12);
  EXPECT_NEAR(e.rpe_translation_rmse_m, std::sqrt(0.08 / 3), 1e-12);
  EXPECT_NEAR(e.rpe_rotation_rmse_rad, 0.0, 1e-12);
  // delta 2: pairs (0,2): (0,-0.2,0), (1,3): (0,0.2,0) -> 0.2.
  EXPECT_NEAR(trajectoryError(gt, est, 2).rpe_translation_rmse_m, 0.2, 1e-12);
}

TEST(TrajectoryError, HandComputedRotationCase) {
  // Pose 2 of the estimate turned by 0.1 rad about z in place: ATE 0; RPE rotation over
  // pairs (0,1), (1,2), (2,3) = 0, 0.1, 0.1 -> sqrt(0.02 / 3); RPE translation: only
  // (2,3), R^T (1,0,0) - (1,0,0) of length 2 sin(0.05) -> that / sqrt(3).
  std::vector<Transform> gt = {at(0, 0, 0), at(1, 0, 0), at(2, 0, 0), at(3, 0, 0)};
  std::vector<Transform> est = gt;
  est[2] = at(2, 0, 0, 0.1);
  const TrajectoryError e = trajectoryError(gt, est);
  EXPECT_NEAR(e.ate_rmse_m, 0.0, 1e-12);
  EXPECT_NEAR(e.rpe_rotation_rmse_rad, std::sqrt(0.02 / 3), 1e-12);
  EXPECT_NEAR(e.rpe_translation_rmse_m, 2 * std::sin(0.05) / std::sqrt(3.0), 1e-12);
}

TEST(TrajectoryError, BadInputIsAUsageError) {
  std::vector<Transform> a = {at(0, 0, 0), at(1, 0, 0), at(2, 0, 0)};
  EXPECT_THROW(trajectoryError(a, {at(0, 0, 0)}), UsageError);
  EXPECT_THROW(trajectoryError({at(0, 0, 0), at(1, 0, 0)}, {at(0, 0, 0), at(1, 0, 0)}), UsageError);
  EXPECT_THROW(trajectoryError(a, a, 0), UsageError);
}

// A smooth orbit over the analytic tabletop: 2.5 mm and 1.1 deg per frame.
Transform orbit(int i) {
  const double az = 0.02 * i;
  const Eigen::Vector3d target(0, 0, 0.01);
  const double el = 65.0 * M_PI / 180.0;
  const Eigen::Vector3d eye =
      target + 0.3 * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  return scenes::lookAt(eye, target, Eigen::Vector3d::UnitZ());
}

FusionParams trackingParams(const Transform& first) {
  FusionParams p;
  p.variant = Variant::Traditional;
  p.voxel_size_m = 0.001;
  p.truncation_m = 0.004;
  // The world of an untracked recording is the first camera: the box in that frame.
  Eigen::AlignedBox3d world(Eigen::Vector3d(-0.14, -0.14, -0.01), Eigen::Vector3d(0.14, 0.14, 0.05));
  Eigen::AlignedBox3d box;
  for (int c = 0; c < 8; ++c)
    box.extend(first.inverse() * world.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  p.bounds = box;
  p.allocation = "sparse";
  return p;
}

TEST(FrameTracker, FollowsASmoothOrbitWithoutPoses) {
  const scenes::Tabletop scene;
  const Intrinsics k = scenes::tabletopIntrinsics();
  static const sensor::ConstantModel noise(0.0005);
  const FusionParams p = trackingParams(orbit(0));
  auto integ = makeIntegrator(p, noise);
  FrameTracker tracker(TrackerParams{}, /*reported_poses=*/false, p.min_depth_m, p.max_depth_m);
  std::vector<Transform> gt, est;
  for (int i = 0; i < 20; ++i) {
    DepthFrame f = scenes::makeFrame(k, orbit(i), scene, i);
    f.T_W_C = Transform::Identity();  // no poses
    const auto pose = tracker.track(integ->volume(), f, k);
    ASSERT_TRUE(pose) << tracker.frames().back().status;
    f.T_W_C = *pose;
    integ->integrate(f, k);
    gt.push_back(orbit(i)), est.push_back(*pose);
  }
  EXPECT_EQ(tracker.frames().front().status, "first");
  for (size_t i = 1; i < tracker.frames().size(); ++i) {
    EXPECT_EQ(tracker.frames()[i].status, "ok");
    EXPECT_GT(tracker.frames()[i].inlier_fraction, 0.5);
  }
  const TrajectoryError e = trajectoryError(gt, est);
  // Total motion 48 mm / 22 deg; exact depth, 1 mm voxels.
  EXPECT_LT(e.ate_rmse_m, 1e-3);
  EXPECT_LT(e.rpe_translation_rmse_m, 5e-4);
  EXPECT_LT(e.rpe_rotation_rmse_rad, 0.1 * M_PI / 180);
  // Tracking errors are not the motion: the orbit moves 2.5 mm per frame.
  EXPECT_GT(translationDistance(gt[0], gt[1]), 2e-3);
}

/// Tracks `n` frames of the orbit without poses; frames odd .. odd + odd_count - 1 get the
/// depth `odd_depth` instead, and must come back lost (not integrated). The per-frame records.
std::vector<TrackedFrame> trackWithOddFrame(int n, int odd,
                                            const std::function<DepthImage(const Intrinsics&)>& odd_depth,
                                            const TrackerParams& tp = {}, int odd_count = 1) {
  const scenes::Tabletop scene;
  const Intrinsics k = scenes::tabletopIntrinsics();
  static const sensor::ConstantModel noise(0.0005);
  const FusionParams p = trackingParams(orbit(0));
  auto integ = makeIntegrator(p, noise);
  FrameTracker tracker(tp, false, p.min_depth_m, p.max_depth_m);
  for (int i = 0; i < n; ++i) {
    DepthFrame f = scenes::makeFrame(k, orbit(i), scene, i);
    const bool is_odd = i >= odd && i < odd + odd_count;
    if (is_odd) f.depth = odd_depth(k);
    f.T_W_C = Transform::Identity();
    const auto pose = tracker.track(integ->volume(), f, k);
    if (is_odd) {
      EXPECT_FALSE(pose);
      continue;
    }
    EXPECT_TRUE(pose) << i << ": " << tracker.frames().back().status;
    if (!pose) continue;
    f.T_W_C = *pose;
    integ->integrate(f, k);
  }
  return tracker.frames();
}

TEST(FrameTracker, AnEmptyFrameIsLostAndNotIntegrated) {
  const auto frames = trackWithOddFrame(6, 3, [](const Intrinsics& k) { return DepthImage(k.width, k.height, 0.0f); });
  ASSERT_EQ(frames.size(), 6u);
  EXPECT_EQ(frames[3].status.rfind("lost: too few pairs", 0), 0u) << frames[3].status;
  EXPECT_FALSE(frames[3].integrated);
  EXPECT_EQ(frames[4].status, "ok");  // re-acquired from the last tracked pose
  EXPECT_EQ(frames[3].toJson()["tracked"], false);
  // TUM output leaves the lost frame out: header + 5 lines.
  const std::string tum = tumTrajectory(frames);
  EXPECT_EQ(std::count(tum.begin(), tum.end(), '\n'), 6);
}

// While lost, the camera keeps moving: two empty frames in a row, and each lost frame's
// pose (the prediction it was tracked from) is the constant-velocity one, 2.5 mm per frame
// on from the last. Against the orbit's true poses (the world is the first camera): with
// coasting both predictions lie within 0.5 mm; without it (max_coast_frames = 0) the second
// is predicted from the last tracked pose at rest, a frame and more behind.
TEST(FrameTracker, LostFramesAreBridgedByConstantVelocity) {
  const auto empty = [](const Intrinsics& k) { return DepthImage(k.width, k.height, 0.0f); };
  TrackerParams rest;
  rest.max_coast_frames = 0;
  const auto coast = trackWithOddFrame(7, 3, empty, {}, 2), still = trackWithOddFrame(7, 3, empty, rest, 2);
  ASSERT_EQ(coast.size(), 7u);
  ASSERT_EQ(still.size(), 7u);
  const auto truth = [](int i) { return Transform(orbit(0).inverse() * orbit(i)); };
  EXPECT_LT(translationDistance(coast[3].T_W_C, truth(3)), 0.5e-3);
  EXPECT_LT(translationDistance(coast[4].T_W_C, truth(4)), 0.5e-3);
  EXPECT_GT(translationDistance(still[4].T_W_C, truth(4)), 4e-3);
  for (const auto* run : {&coast, &still}) {
    EXPECT_EQ((*run)[5].status, "ok");
    EXPECT_EQ((*run)[6].status, "ok");
  }
}

// Something else in front of the camera: five large balls resting on, or up to 16 mm
// above, where the tabletop's floor was, away from its balls (a frame of another recording).
struct OtherScene {
  std::optional<double> operator()(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    std::optional<double> best;
    for (int i = 0; i < 5; ++i) {
      const double r = 0.03 + 0.004 * i;
      const Eigen::Vector3d c(-0.08 + 0.04 * i, 0.06 * std::sin(1.3 * i), r + 0.004 * i);
      const auto s = scenes::sphereHit(c, r)(o, d);
      if (s && *s > 0 && (!best || *s < *best)) best = s;
    }
    return best;
  }
};

TEST(FrameTracker, AFrameOfAnotherSceneIsLostAndReported) {
  const auto frames = trackWithOddFrame(
      7, 4, [](const Intrinsics& k) { return scenes::makeFrame(k, orbit(4), OtherScene{}, 4).depth; });
  ASSERT_EQ(frames.size(), 7u);
  const nlohmann::json lost = frames[4].toJson();
  EXPECT_EQ(lost["status"].get<std::string>().rfind("lost: ", 0), 0u) << lost.dump();
  EXPECT_EQ(lost["tracked"], false);
  EXPECT_EQ(lost["integrated"], false);
  // The frames around it are tracked with most samples paired; the lost one is not.
  EXPECT_GT(frames[3].inlier_fraction, 0.5);
  EXPECT_EQ(frames[5].status, "ok");
  EXPECT_EQ(frames[6].status, "ok");
}

TEST(FrameTracker, RefinesPerturbedReportedPoses) {
  const scenes::Tabletop scene;
  const Intrinsics k = scenes::tabletopIntrinsics();
  static const sensor::ConstantModel noise(0.0005);
  FusionParams p = trackingParams(Transform::Identity());
  p.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.14, -0.14, -0.01), Eigen::Vector3d(0.14, 0.14, 0.05));
  auto integ = makeIntegrator(p, noise);
  FrameTracker tracker(TrackerParams{}, true, p.min_depth_m, p.max_depth_m);
  double reported_err = 0, tracked_err = 0;
  for (int i = 0; i < 15; ++i) {
    DepthFrame f = scenes::makeFrame(k, orbit(i), scene, i);
    // A drift growing to 4.2 mm / 0.7 deg at the last frame.
    f.T_W_C = scenes::perturb(orbit(i), Eigen::Vector3d(0.3e-3 * i, -0.1e-3 * i, 0), Eigen::Vector3d(1, 1, 0),
                              0.05 * i * M_PI / 180);
    const auto pose = tracker.track(integ->volume(), f, k);
    ASSERT_TRUE(pose);
    reported_err += translationDistance(f.T_W_C, orbit(i));
    tracked_err += translationDistance(*pose, orbit(i));
    f.T_W_C = *pose;
    integ->integrate(f, k);
  }
  EXPECT_LT(tracked_err, 0.2 * reported_err);
}

TEST(FrameTracker, ParsesAndValidates) {
  EXPECT_EQ(parseTracking("icp"), Tracking::Icp);
  EXPECT_EQ(parseTracking("none"), Tracking::None);
  EXPECT_THROW(parseTracking("orb"), UsageError);
  TrackerParams bad;
  bad.iterations = {};
  EXPECT_THROW(FrameTracker(bad, false, 0.1, 2.0), DataError);
}

}  // namespace
