// Hand-eye calibration on synthetic views with known ground truth.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>

#include "probgrasp/calib/handeye.hpp"
#include "probgrasp/calib/target.hpp"
#include "probgrasp/core/error.hpp"
#include "synthetic_views.hpp"

namespace probgrasp::calib {
namespace {

Transform groundTruthY(HandEyeMode mode) {
  Transform y = Transform::Identity();
  if (mode == HandEyeMode::EyeInHand) {  // target on the table in front of the robot
    y.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    y.translation() = Eigen::Vector3d(0.6, -0.1, 0.02);
  } else {  // target on the flange, 10 cm out
    y.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    y.translation() = Eigen::Vector3d(-0.11, -0.11, 0.1);
  }
  return y;
}

Transform groundTruthXFor(HandEyeMode mode) {
  if (mode == HandEyeMode::EyeInHand) return test::groundTruthX();
  Transform x = test::lookAt(Eigen::Vector3d(1.2, 0.4, 0.9), Eigen::Vector3d(0.5, 0, 0.3), 0.2);  // T_B_C
  return x;
}

class NoiseFree : public ::testing::TestWithParam<std::tuple<HandEyeMethod, HandEyeMode>> {};

TEST_P(NoiseFree, RecoversGroundTruth) {
  const auto [method, mode] = GetParam();
  const Transform X = groundTruthXFor(mode), Y = groundTruthY(mode);
  const auto views = test::makeViews(mode, X, Y, 12, 0.0, 1);
  HandEyeParams p;
  p.method = method;
  p.mode = mode;
  HandEyeResult r;
  try {
    r = calibrateHandEye(views, test::testIntrinsics(), p);
  } catch (const DataError& e) {
    // OpenCV 4.6's Andreff fails on exact data (opencv/opencv#17986, #24871): it must at
    // least surface as a DataError naming the method, never as a wrong answer.
    ASSERT_EQ(method, HandEyeMethod::Andreff) << e.what();
    EXPECT_NE(std::string(e.what()).find("andreff"), std::string::npos);
    return;
  }
  EXPECT_LT(translationDistance(r.X, X), 1e-6);
  EXPECT_LT(rotationAngle(r.X, X), 1e-6);
  EXPECT_LT(translationDistance(r.Y, Y), 1e-6);
  EXPECT_LT(rotationAngle(r.Y, Y), 1e-6);
  EXPECT_LT(r.rms_px, 1e-6);
  EXPECT_LT(r.mean_position_diff_m, 1e-6);
  ASSERT_EQ(r.images.size(), views.size());
}

INSTANTIATE_TEST_SUITE_P(AllMethods, NoiseFree,
                         ::testing::Combine(::testing::Values(HandEyeMethod::Tsai, HandEyeMethod::Park,
                                                              HandEyeMethod::Horaud, HandEyeMethod::Andreff,
                                                              HandEyeMethod::Daniilidis),
                                            ::testing::Values(HandEyeMode::EyeInHand, HandEyeMode::EyeToHand)));

TEST(HandEye, TsaiClosedFormIsExactWithoutNoise) {
  const Transform X = test::groundTruthX(), Y = groundTruthY(HandEyeMode::EyeInHand);
  const auto views = test::makeViews(HandEyeMode::EyeInHand, X, Y, 10, 0.0, 1);
  HandEyeParams p;
  p.refine = false;
  const auto r = calibrateHandEye(views, test::testIntrinsics(), p);
  EXPECT_LT(translationDistance(r.X_initial, X), 1e-6);
  EXPECT_LT(rotationAngle(r.X_initial, X), 1e-6);
  EXPECT_EQ(r.ceres_iterations, 0);
}

TEST(HandEye, SensibleWithPixelNoise) {
  const Transform X = test::groundTruthX(), Y = groundTruthY(HandEyeMode::EyeInHand);
  const double noise_px = 0.5;
  const auto views = test::makeViews(HandEyeMode::EyeInHand, X, Y, 15, noise_px, 7);
  const auto r = calibrateHandEye(views, test::testIntrinsics(), HandEyeParams{});
  EXPECT_LT(translationDistance(r.X, X), 3e-3);
  EXPECT_LT(rotationAngle(r.X, X), 0.3 * M_PI / 180);
  // rms_px is per point (2D distance): with N(0, s^2) per coordinate, E|e|^2 = 2 s^2, and
  // 3000 residuals against 12 parameters leave that almost unchanged.
  EXPECT_GT(r.rms_px, 0.9 * std::sqrt(2.0) * noise_px);
  EXPECT_LT(r.rms_px, 1.05 * std::sqrt(2.0) * noise_px);
  // Refinement minimises reprojection error, so it cannot end above its closed-form start.
  EXPECT_LE(r.rms_px, r.initial_rms_px + 1e-12);
}

TEST(HandEye, RefiningIntrinsicsRecoversPerturbedFocalLength) {
  const Transform X = test::groundTruthX(), Y = groundTruthY(HandEyeMode::EyeInHand);
  const auto views = test::makeViews(HandEyeMode::EyeInHand, X, Y, 15, 0.0, 3);
  Intrinsics wrong = test::testIntrinsics();
  wrong.fx = 560, wrong.fy = 545, wrong.cx = 323;
  HandEyeParams p;
  p.refine_intrinsics = true;
  const auto r = calibrateHandEye(views, wrong, p);
  EXPECT_EQ(r.chosen, "refined_intrinsics") << r.intrinsics_refused << " / " << r.choice_reason;
  EXPECT_NEAR(r.intrinsics.fx, 550, 1e-4);
  EXPECT_NEAR(r.intrinsics.fy, 550, 1e-4);
  EXPECT_NEAR(r.intrinsics.cx, 320, 1e-4);
  EXPECT_LT(translationDistance(r.X, X), 1e-6);
}

TEST(HandEye, TooFewViewsIsDataError) {
  const auto views =
      test::makeViews(HandEyeMode::EyeInHand, test::groundTruthX(), groundTruthY(HandEyeMode::EyeInHand), 2, 0, 1);
  EXPECT_THROW(calibrateHandEye(views, test::testIntrinsics(), HandEyeParams{}), DataError);
}

TEST(HandEye, PnPWithTooFewPointsIsDataError) {
  EXPECT_THROW(solveTargetPose({{1, 2}, {3, 4}}, {{0, 0, 0}, {1, 0, 0}}, test::testIntrinsics(), "img.png"), DataError);
}

TEST(HandEye, ParsesMethodsAndModes) {
  for (auto m : {HandEyeMethod::Tsai, HandEyeMethod::Park, HandEyeMethod::Horaud, HandEyeMethod::Andreff,
                 HandEyeMethod::Daniilidis})
    EXPECT_EQ(parseHandEyeMethod(toString(m)), m);
  EXPECT_EQ(parseHandEyeMode("eye-to-hand"), HandEyeMode::EyeToHand);
  EXPECT_THROW(parseHandEyeMethod("tsai-lenz2"), UsageError);
  EXPECT_THROW(parseHandEyeMode("eye-on-hand"), UsageError);
}

TEST(HandEye, YamlHoldsTheTransform) {
  const Transform X = test::groundTruthX(), Y = groundTruthY(HandEyeMode::EyeInHand);
  const auto r = calibrateHandEye(test::makeViews(HandEyeMode::EyeInHand, X, Y, 8, 0, 1), test::testIntrinsics(), {});
  const YAML::Node y = YAML::Load(handEyeYaml(r));
  EXPECT_EQ(y["parent"].as<std::string>(), "flange");
  const Transform back = transformFromXyzQuat(
      {y["x"].as<double>(), y["y"].as<double>(), y["z"].as<double>()},
      {y["qx"].as<double>(), y["qy"].as<double>(), y["qz"].as<double>(), y["qw"].as<double>()}, "yaml", "pose");
  EXPECT_LT(translationDistance(back, X), 1e-6);
  EXPECT_LT(rotationAngle(back, X), 1e-6);
  EXPECT_NEAR(y["matrix"][0][3].as<double>(), X.translation().x(), 1e-6);
  // Robot-config form: camera: {parent, xyz_m, rpy_rad} with R = Rz(yaw) Ry(pitch) Rx(roll).
  const auto cam = y["camera"];
  EXPECT_EQ(cam["parent"].as<std::string>(), "flange");
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(cam["rpy_rad"][2].as<double>(), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(cam["rpy_rad"][1].as<double>(), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(cam["rpy_rad"][0].as<double>(), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_LT((R - X.linear()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(cam["xyz_m"][2].as<double>(), X.translation().z(), 1e-6);
  const auto j = toJson(r);
  EXPECT_EQ(j["images"].size(), 8u);
  EXPECT_TRUE(j.contains("T_E_C"));
}

}  // namespace
}  // namespace probgrasp::calib

namespace probgrasp::calib {
namespace {
// Views whose camera poses differ by rotations about the target's vertical axis only
// (a turntable motion): T_T_C_i = Rz(a_i) T_T_C_0 about the grid centre.
std::vector<HandEyeObservation> oneAxisViews(HandEyeMode mode, int n) {
  auto views = test::makeViews(mode, groundTruthXFor(mode), groundTruthY(mode), n, 0.0, 1);
  const auto model = targetPoints(parseTargetSpec("mcircles:10x10:0.0254"));
  const auto k = test::testIntrinsics();
  const Eigen::Vector3d centre(0.1143, 0.1143, 0);
  const Transform T_T_C0 = test::lookAt(centre + Eigen::Vector3d(0.3, 0.0, 0.45), centre, 0.0);
  for (int i = 0; i < n; ++i) {
    Transform Rz = Transform::Identity();
    Rz.linear() = Eigen::AngleAxisd(0.25 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Rz.translation() = centre - Rz.linear() * centre;
    const Transform T_C_T = (Rz * T_T_C0).inverse();
    const Transform M = groundTruthXFor(mode) * T_C_T * groundTruthY(mode).inverse();
    views[static_cast<size_t>(i)].T_B_E = mode == HandEyeMode::EyeInHand ? Transform(M.inverse()) : M;
    views[static_cast<size_t>(i)].image_points.clear();
    for (const auto& p : model) {
      const Eigen::Vector3d c = T_C_T * p;
      views[static_cast<size_t>(i)].image_points.emplace_back(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
    }
  }
  return views;
}

std::vector<Transform> posesOf(const std::vector<HandEyeObservation>& views) {
  std::vector<Transform> poses;
  for (const auto& v : views) poses.push_back(v.T_B_E);
  return poses;
}
}  // namespace

// Rotations about one axis leave X's rotation about it unobservable: a DataError naming
// the robot poses, in both modes, for every method.
TEST(HandEye, OneAxisMotionIsDataError) {
  for (HandEyeMode mode : {HandEyeMode::EyeInHand, HandEyeMode::EyeToHand}) {
    const auto views = oneAxisViews(mode, 8);
    EXPECT_LT(rotationAxisSpread(posesOf(views), mode), 1e-6);
    for (HandEyeMethod method : {HandEyeMethod::Tsai, HandEyeMethod::Park, HandEyeMethod::Daniilidis}) {
      HandEyeParams p;
      p.mode = mode;
      p.method = method;
      try {
        calibrateHandEye(views, test::testIntrinsics(), p);
        ADD_FAILURE() << "one-axis motion accepted, mode " << toString(mode);
      } catch (const DataError& e) {
        EXPECT_NE(std::string(e.what()).find("T_B_E"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("one axis"), std::string::npos) << e.what();
      }
    }
  }
}

// The spread measure against hand-made rotations. Two views: one relative rotation, one
// axis, spread 0. Three views I, A = R(a, theta), B = R(b, theta) (eye-to-hand: M = T_B_E):
// the pair rotation vectors are -theta a, -theta b and r(A B^-1) = theta (a - b) + O(theta^2)
// (BCH), so with a small theta the spread is sqrt(l2 / l1) of a a^T + b b^T + (a-b)(a-b)^T.
TEST(HandEye, RotationAxisSpreadClosedForm) {
  auto rot = [](const Eigen::Vector3d& axis, double angle) {
    Transform t = Transform::Identity();
    t.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    return t;
  };
  const Transform I = Transform::Identity();
  EXPECT_NEAR(rotationAxisSpread({I, rot(Eigen::Vector3d::UnitZ(), 0.5)}, HandEyeMode::EyeToHand), 0.0, 1e-12);
  EXPECT_EQ(rotationAxisSpread({I, I, I}, HandEyeMode::EyeToHand), 0.0);
  const double theta = 1e-4;
  for (double t : {0.05, 0.3, 1.0, M_PI / 2}) {
    const Eigen::Vector3d a = Eigen::Vector3d::UnitZ(), b(std::sin(t), 0, std::cos(t));
    const Eigen::Matrix3d S = a * a.transpose() + b * b.transpose() + (a - b) * (a - b).transpose();
    const Eigen::Vector3d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvalues();
    EXPECT_NEAR(rotationAxisSpread({I, rot(a, theta), rot(b, theta)}, HandEyeMode::EyeToHand), std::sqrt(l[1] / l[2]),
                1e-3)
        << t;
  }
}

// A well-spread set passes the check and still calibrates exactly.
TEST(HandEye, SpreadMotionPasses) {
  for (HandEyeMode mode : {HandEyeMode::EyeInHand, HandEyeMode::EyeToHand}) {
    const auto views = test::makeViews(mode, groundTruthXFor(mode), groundTruthY(mode), 10, 0.0, 1);
    EXPECT_GT(rotationAxisSpread(posesOf(views), mode), HandEyeParams{}.min_rotation_axis_spread);
    HandEyeParams p;
    p.mode = mode;
    p.refine = false;
    const auto r = calibrateHandEye(views, test::testIntrinsics(), p);
    EXPECT_LT(translationDistance(r.X_initial, groundTruthXFor(mode)), 1e-6);
  }
}

}  // namespace probgrasp::calib
