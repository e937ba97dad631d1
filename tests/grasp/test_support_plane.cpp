// The support plane (support_plane.hpp): the RANSAC fit recovers a known plane from a noisy
// cloud with outliers, as the closed-form least-squares fit of the true inliers does; the
// acceptance test refuses a wall and a cloud without a dominant plane; coefficients are
// normalized and bad ones name the field.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>

#include "probgrasp/core/error.hpp"
#include "probgrasp/grasp/support_plane.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;

namespace {

// The closed form: the least-squares plane through points is the one through their mean
// whose normal is the covariance's eigenvector of the smallest eigenvalue.
SupportPlane leastSquaresPlane(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& up) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : pts) C += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (n.dot(up) < 0) n = -n;
  return {n, n.dot(mean)};
}

struct Cloud {
  std::vector<Eigen::Vector3d> all, inliers;
};

// Points on n.x = d over a 0.6 m square with Gaussian noise sigma_m along n, plus uniform
// outliers in the box above and below the plane.
Cloud noisyPlane(const SupportPlane& truth, size_t n_in, size_t n_out, double sigma_m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3), uz(-0.2, 0.3);
  std::normal_distribution<double> noise(0.0, sigma_m);
  const Eigen::Vector3d e1 = truth.normal.unitOrthogonal(), e2 = truth.normal.cross(e1);
  const Eigen::Vector3d origin = truth.offset_m * truth.normal;
  Cloud c;
  for (size_t i = 0; i < n_in; ++i) {
    const Eigen::Vector3d p = origin + u(rng) * e1 + u(rng) * e2 + noise(rng) * truth.normal;
    c.inliers.push_back(p);
    c.all.push_back(p);
  }
  for (size_t i = 0; i < n_out; ++i) c.all.emplace_back(u(rng), u(rng), truth.offset_m + uz(rng));
  std::shuffle(c.all.begin(), c.all.end(), rng);
  return c;
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

TEST(SupportPlane, RansacRecoversANoisyTiltedPlaneWithOutliers) {
  const SupportPlane truth = planeFromCoefficients(Eigen::Vector4d(0.1, -0.2, 1.0, 0.03), "truth");
  const Cloud c = noisyPlane(truth, 3000, 1500, 0.001, 7);
  const PlaneFit fit = fitSupportPlane(c.all, {});
  ASSERT_TRUE(fit.plane) << fit.rejected;
  const SupportPlane closed = leastSquaresPlane(c.inliers, Eigen::Vector3d::UnitZ());
  // The closed form of the true inliers is itself within noise of the truth...
  EXPECT_LT(angleBetween(closed.normal, truth.normal), 0.2 * M_PI / 180);
  EXPECT_NEAR(closed.offset_m, truth.offset_m, 2e-4);
  // ...and the RANSAC fit (refined on its inliers, which include the outliers within the
  // 5 mm threshold) agrees with it.
  EXPECT_LT(angleBetween(fit.plane->normal, closed.normal), 0.5 * M_PI / 180);
  EXPECT_NEAR(fit.plane->offset_m, closed.offset_m, 1e-3);
  EXPECT_NEAR(fit.plane->normal.norm(), 1.0, 1e-9);
  EXPECT_GT(fit.plane->normal.z(), 0.0);  // turned to point up
  // Nearly every true inlier (|noise| < 5 sigma) and few outliers are inliers.
  EXPECT_GE(fit.inliers, 2950u);
  EXPECT_LE(fit.inliers, 3000u + 60u);
  EXPECT_EQ(fit.points, c.all.size());
  // Deterministic: the same cloud gives the same plane.
  const PlaneFit again = fitSupportPlane(c.all, {});
  ASSERT_TRUE(again.plane);
  EXPECT_EQ(again.plane->normal, fit.plane->normal);
  EXPECT_EQ(again.plane->offset_m, fit.plane->offset_m);
}

TEST(SupportPlane, RefusesAWallAndACloudWithoutADominantPlane) {
  // A wall (normal along x): tilted 90 deg from up.
  const Cloud wall = noisyPlane(planeFromCoefficients(Eigen::Vector4d(1, 0, 0, 0.1), "wall"), 2000, 0, 0.001, 3);
  const PlaneFit w = fitSupportPlane(wall.all, {});
  EXPECT_FALSE(w.plane);
  EXPECT_NE(w.rejected.find("tilted"), std::string::npos) << w.rejected;
  // A table of 300 points among 3000 outliers: RANSAC finds it, but it holds less than
  // 20 % of the points.
  const Cloud small = noisyPlane(planeFromCoefficients(Eigen::Vector4d(0, 0, 1, 0), "t"), 300, 3000, 0.001, 5);
  const PlaneFit b = fitSupportPlane(small.all, {});
  EXPECT_FALSE(b.plane);
  EXPECT_NE(b.rejected.find("holds"), std::string::npos) << b.rejected;
  PlaneFitParams loose;
  loose.min_inlier_fraction = 0.05;
  const PlaneFit bl = fitSupportPlane(small.all, loose);
  ASSERT_TRUE(bl.plane) << bl.rejected;
  EXPECT_GT(bl.plane->normal.z(), 0.999);
  // Too few points.
  EXPECT_FALSE(fitSupportPlane(std::vector<Eigen::Vector3d>(2, Eigen::Vector3d::Zero()), {}).plane);
}

TEST(SupportPlane, CoefficientsAreNormalizedAndCheckedByField) {
  const SupportPlane p = planeFromCoefficients(Eigen::Vector4d(0, 0, 2, 0.5), "f");
  EXPECT_EQ(p.normal, Eigen::Vector3d::UnitZ());
  EXPECT_DOUBLE_EQ(p.offset_m, 0.25);
  EXPECT_DOUBLE_EQ(p.height(Eigen::Vector3d(1, 2, 1.0)), 0.75);
  try {
    planeFromCoefficients(Eigen::Vector4d(0, 0, 0, 1), "Field::plane");
    FAIL() << "a zero normal was accepted";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("Field::plane: ", 0), 0u) << e.what();
  }
  EXPECT_THROW(planeFromCoefficients(Eigen::Vector4d(0, 0, 1, NAN), "f"), UsageError);
}
