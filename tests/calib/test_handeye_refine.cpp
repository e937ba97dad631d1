// The hand-eye refinement must not make a calibration worse (issue 18): synthetic views
// with known X, robot pose error and pixel noise; the default (auto) result is compared
// with the closed form against the ground truth.
#include <gtest/gtest.h>

#include <cstdio>

#include "probgrasp/calib/handeye.hpp"
#include "probgrasp/core/error.hpp"
#include "synthetic_views.hpp"

namespace probgrasp::calib {
namespace {

constexpr double kDeg = M_PI / 180.0;

Transform targetInBase() {
  Transform y = Transform::Identity();
  y.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  y.translation() = Eigen::Vector3d(0.6, -0.1, 0.02);
  return y;
}

struct Case {
  int views;
  double robot_m, robot_deg, pixel_px;
};

std::vector<HandEyeObservation> noisyViews(const Case& c, std::uint64_t seed) {
  auto views = test::makeRandomViews(test::groundTruthX(), targetInBase(), c.views, c.pixel_px, seed);
  test::perturbRobotPoses(views, c.robot_m, c.robot_deg * kDeg, seed);
  return views;
}

// An error measure that weighs 1 mm like 0.1 deg (the tolerances of the sweep).
double poseError(const Transform& a, const Transform& b) {
  return translationDistance(a, b) / 1e-3 + rotationAngle(a, b) / (0.1 * kDeg);
}

// Sweep over views 6-20, robot pose error 0.1-1 mm / 0.01-0.1 deg and pixel noise 0.2-0.5 px,
// three seeds each, default parameters (robot sigma 0.1 mm whatever the true error).
// A data-driven choice cannot be better on every seed (with 1 mm robot error the two
// solutions differ by less than their own error), so the claims are: the auto choice is
// never much worse than the closed form on any set (25 % + 0.2 mm-equivalents), and no
// worse in total over the sweep; while the unchecked refinement, on its own, is.
TEST(HandEyeRefine, DefaultIsNeverWorseThanTheClosedForm) {
  const Case cases[] = {{6, 1e-4, 0.01, 0.2},  {6, 1e-3, 0.1, 0.5},   {8, 3e-4, 0.03, 0.3},  {8, 1e-3, 0.1, 0.2},
                        {12, 1e-4, 0.01, 0.5}, {12, 1e-3, 0.05, 0.3}, {20, 1e-4, 0.01, 0.2}, {20, 1e-3, 0.1, 0.5}};
  const Transform X = test::groundTruthX();
  double sum_closed = 0, sum_chosen = 0, sum_refined = 0;
  for (const Case& c : cases)
    for (std::uint64_t seed : {11u, 12u, 13u}) {
      const auto views = noisyViews(c, seed);
      const HandEyeResult r = calibrateHandEye(views, test::testIntrinsics(), HandEyeParams{});
      ASSERT_EQ(r.candidates.size(), 3u);  // closed_form, refined, refined_uncertain_robot
      const double e_closed = poseError(r.X_initial, X), e_chosen = poseError(r.X, X);
      const double e_refined = poseError(r.candidates[1].X, X);
      const double e_uncertain = poseError(r.candidates[2].X, X);
      std::printf(
          "views %2d robot %.1f mm %.2f deg pixel %.1f seed %llu: X error closed %.3f refined %.3f uncertain-robot "
          "%.3f "
          "-> %s\n",
          c.views, c.robot_m * 1e3, c.robot_deg, c.pixel_px, static_cast<unsigned long long>(seed), e_closed, e_refined,
          e_uncertain, r.chosen.c_str());
      EXPECT_LE(e_chosen, 1.25 * e_closed + 0.2) << c.views << " views, seed " << seed;
      // A refinement is only chosen when its leave-one-view-out RMS is >= 5 % lower.
      const auto& lc = r.candidates[0].check;
      ASSERT_EQ(lc.n_views, views.size());
      for (const auto& cand : r.candidates)
        if (cand.name == r.chosen && r.chosen != "closed_form")
          EXPECT_LT(cand.check.lovo_rms_px, 0.95 * lc.lovo_rms_px);
      sum_closed += e_closed, sum_chosen += e_chosen, sum_refined += std::max(e_refined, e_uncertain);
    }
  std::printf("total X error: closed %.3f, refined %.3f, auto %.3f\n", sum_closed, sum_refined, sum_chosen);
  EXPECT_LE(sum_chosen, sum_closed);
  EXPECT_GT(sum_refined, sum_closed);  // the worse refinement, unchecked: why the check is needed
}

TEST(HandEyeRefine, IntrinsicsFromFewViewsAreRefused) {
  const auto views = noisyViews(Case{8, 3e-4, 0.03, 0.3}, 5);
  HandEyeParams p;
  p.refine_intrinsics = true;
  Intrinsics k = test::testIntrinsics();
  const HandEyeResult r = calibrateHandEye(views, k, p);
  EXPECT_NE(r.intrinsics_refused.find("8 views < min_views_for_intrinsics 12"), std::string::npos)
      << r.intrinsics_refused;
  EXPECT_EQ(r.intrinsics.fx, k.fx);
  EXPECT_EQ(r.intrinsics.fy, k.fy);
  for (const auto& c : r.candidates) EXPECT_NE(c.name, "refined_intrinsics");
}

TEST(HandEyeRefine, PoorlyDeterminedIntrinsicsAreRefused) {
  // Enough views but a loose conditioning demand that no planar set meets: the refusal
  // names the relative sigma it measured.
  const auto views = noisyViews(Case{14, 3e-4, 0.03, 0.5}, 6);
  HandEyeParams p;
  p.refine_intrinsics = true;
  p.max_intrinsics_rel_sigma = 1e-7;
  const HandEyeResult r = calibrateHandEye(views, test::testIntrinsics(), p);
  EXPECT_NE(r.intrinsics_refused.find("poorly determined"), std::string::npos) << r.intrinsics_refused;
  EXPECT_EQ(r.intrinsics.fx, test::testIntrinsics().fx);
}

TEST(HandEyeRefine, CheckPredictsHeldOutViewsExactlyWithoutNoise) {
  const auto views = noisyViews(Case{8, 0, 0, 0}, 3);
  const HandEyeResult r = calibrateHandEye(views, test::testIntrinsics(), HandEyeParams{});
  ASSERT_EQ(r.candidates.size(), 3u);
  for (const auto& c : r.candidates) {
    EXPECT_EQ(c.check.n_views, 8u);
    EXPECT_LT(c.check.lovo_rms_px, 1e-6) << c.name;
    EXPECT_LT(c.check.lovo_translation_m, 1e-8) << c.name;
    EXPECT_LT(c.check.spread_rotation_deg, 1e-6) << c.name;
    EXPECT_LT(c.check.spread_translation_m, 1e-8) << c.name;
  }
}

TEST(HandEyeRefine, SpreadIsTheRmsOfTheTargetPosesAboutTheirMean) {
  // Exact image points, a translation error of each flange pose: Y_i = T_B_E_i X T_C_T_i
  // (T_C_T_i exact, from the generator) with the calibrated X; the spread is the RMS
  // distance of their origins from the mean origin (the chordal mean's translation).
  const Transform X = test::groundTruthX(), Y = targetInBase();
  auto views = test::makeRandomViews(X, Y, 10, 0.0, 4);
  std::vector<Transform> T_C_T;
  for (size_t i = 0; i < views.size(); ++i) {
    T_C_T.push_back(X.inverse() * views[i].T_B_E.inverse() * Y);
    Transform d = Transform::Identity();
    d.translation() = Eigen::Vector3d(1e-3 * ((i % 3) - 1.0), 0.5e-3 * (i % 2), 0);
    views[i].T_B_E = views[i].T_B_E * d;
  }
  HandEyeParams p;
  p.refine = false;
  const HandEyeResult r = calibrateHandEye(views, test::testIntrinsics(), p);
  std::vector<Eigen::Vector3d> origins;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < views.size(); ++i) {
    origins.push_back((views[i].T_B_E * r.X * T_C_T[i]).translation());
    mean += origins.back() / static_cast<double>(views.size());
  }
  double sum = 0;
  for (const auto& o : origins) sum += (o - mean).squaredNorm();
  const double want = std::sqrt(sum / views.size());
  EXPECT_GT(want, 3e-4);
  // PnP of exact points reproduces T_C_T_i to ~1e-9 m.
  EXPECT_NEAR(r.candidates[0].check.spread_translation_m, want, 1e-7);
}

}  // namespace
}  // namespace probgrasp::calib
