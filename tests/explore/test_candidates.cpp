// Eq 61-63 (THESIS-NOTES note 9) against hand computation and finite differences; Alg 3
// (note 10) on axis-parallel rays, misses and brute-force sampling.
#include <cmath>

#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/explore/candidates.hpp"
#include "probgrasp/explore/ray_box.hpp"

using namespace probgrasp;
using namespace probgrasp::explore;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Distance from p to the closest point of the box (0 inside).
double boxDistance(const Eigen::AlignedBox3d& b, const Eigen::Vector3d& p) {
  return (p - p.cwiseMax(b.min()).cwiseMin(b.max())).norm();
}
}  // namespace

TEST(Candidates, Table9SetThetaMajorPhiFrom45To360) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(0.47, -0.03, 0.0), Eigen::Vector3d(0.53, 0.03, 0.12));
  const auto c = makeCandidates(box, CandidateParams{});
  ASSERT_EQ(c.size(), 16u);
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(c[i].index, i);
    EXPECT_NEAR(c[i].theta_rad, (i < 8 ? 15.0 : 30.0) * kPi / 180.0, 1e-15);
    EXPECT_NEAR(c[i].phi_rad, (i % 8 + 1) * 45.0 * kPi / 180.0, 1e-12);
  }
}

TEST(Candidates, PositionAndOrientationByHand) {
  // Box 6 x 6 x 12 cm: half diagonal = sqrt(0.0036 + 0.0036 + 0.0144) / 2 = 0.0734847 m;
  // r = 0.0734847 + 0.25 + 0.01 = 0.3334847 m.
  const Eigen::AlignedBox3d box(Eigen::Vector3d(0.47, -0.03, 0.0), Eigen::Vector3d(0.53, 0.03, 0.12));
  const auto c = makeCandidates(box, CandidateParams{});
  const double r = 0.0734846922834953 + 0.26;
  EXPECT_NEAR(candidateRadius(box, CandidateParams{}), r, 1e-12);
  // k = 1, theta = 15 deg, phi = 45 deg: sin15 = 0.258819, cos15 = 0.965926, cos45 = sin45 = 0.707107.
  const Eigen::Vector3d p = c[0].T_W_C.translation();
  EXPECT_NEAR(p.x(), 0.5 + r * 0.2588190451 * 0.7071067812, 1e-9);
  EXPECT_NEAR(p.y(), 0.0 + r * 0.2588190451 * 0.7071067812, 1e-9);
  EXPECT_NEAR(p.z(), 0.06 + r * 0.9659258263, 1e-9);
  // Optical axis to the centre; x = (-sin phi, cos phi, 0); y = z x x; right-handed.
  const Eigen::Matrix3d R = c[0].T_W_C.linear();
  EXPECT_TRUE(R.col(2).isApprox((box.center() - p).normalized(), 1e-12));
  EXPECT_TRUE(R.col(0).isApprox(Eigen::Vector3d(-0.7071067812, 0.7071067812, 0), 1e-9));
  EXPECT_TRUE(R.col(1).isApprox(R.col(2).cross(R.col(0)), 1e-12));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(Candidates, AxesFollowRisingPhiAndThetaByFiniteDifferences) {
  const Eigen::Vector3d centre(0.1, -0.2, 0.3);
  const double r = 0.4, h = 1e-6;
  for (double theta : {0.2, 0.5, 1.2})
    for (double phi : {0.3, 2.0, 4.5}) {
      const Transform T = candidatePose(centre, theta, phi, r);
      const Eigen::Vector3d dphi = candidatePose(centre, theta, phi + h, r).translation() - T.translation();
      const Eigen::Vector3d dtheta = candidatePose(centre, theta + h, phi, r).translation() - T.translation();
      const Eigen::Vector3d dr = candidatePose(centre, theta, phi, r + h).translation() - T.translation();
      EXPECT_TRUE(T.linear().col(0).isApprox(dphi.normalized(), 1e-5));    // image x: rising phi
      EXPECT_TRUE(T.linear().col(1).isApprox(dtheta.normalized(), 1e-5));  // image y: rising theta
      EXPECT_TRUE(T.linear().col(2).isApprox(-dr.normalized(), 1e-5));     // eq 63: -u_r
      EXPECT_NEAR((T.translation() - centre).norm(), r, 1e-12);
      // theta from the vertical (note 9)
      EXPECT_NEAR(std::acos((T.translation() - centre).z() / r), theta, 1e-9);
    }
}

TEST(Candidates, SphereKeepsTheMinimumRangeFromTheBox) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-0.05, -0.02, 0.0), Eigen::Vector3d(0.07, 0.03, 0.2));
  CandidateParams p;
  p.theta_deg = {0, 15, 30, 45, 60, 75, 90};
  p.phi_count = 36;
  for (const auto& c : makeCandidates(box, p)) EXPECT_GT(boxDistance(box, c.T_W_C.translation()), p.min_range_m);
  p.radius_m = 0.5;
  EXPECT_DOUBLE_EQ(makeCandidates(box, p)[3].radius_m, 0.5);
}

TEST(Candidates, BadParametersAreUsageErrors) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  CandidateParams p;
  p.theta_deg = {15, 95};
  EXPECT_THROW(makeCandidates(box, p), UsageError);
  p = {};
  p.phi_count = 0;
  EXPECT_THROW(makeCandidates(box, p), UsageError);
  p = {};
  p.min_range_m = -1;
  EXPECT_THROW(makeCandidates(box, p), UsageError);
  EXPECT_THROW(makeCandidates(Eigen::AlignedBox3d(Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones()), {}), UsageError);
}

TEST(RayBox, AxisParallelRays) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 2, 3));
  RayInterval i = intersectRayBox({-1, 0.5, 0.5}, {1, 0, 0}, box);
  EXPECT_TRUE(i.hit());
  EXPECT_DOUBLE_EQ(i.d_min, 1.0);
  EXPECT_DOUBLE_EQ(i.d_max, 2.0);
  i = intersectRayBox({0.5, 1.0, 5.0}, {0, 0, -1}, box);
  EXPECT_DOUBLE_EQ(i.d_min, 2.0);
  EXPECT_DOUBLE_EQ(i.d_max, 5.0);
  // Parallel to x but outside the y slab: no 0 * inf = NaN, a miss.
  EXPECT_FALSE(intersectRayBox({-1, 2.5, 0.5}, {1, 0, 0}, box).hit());
  // On a face plane of the parallel axis still counts as inside the slab.
  EXPECT_TRUE(intersectRayBox({-1, 0.0, 0.5}, {1, 0, 0}, box).hit());
  // Origin inside: d_min < 0 < d_max.
  i = intersectRayBox({0.5, 1.0, 1.0}, {0, 1, 0}, box);
  EXPECT_DOUBLE_EQ(i.d_min, -1.0);
  EXPECT_DOUBLE_EQ(i.d_max, 1.0);
}

TEST(RayBox, ObliqueMissesAndBruteForce) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-0.1, 0.2, 0.0), Eigen::Vector3d(0.3, 0.5, 0.4));
  EXPECT_FALSE(intersectRayBox({-1, -1, 0.2}, Eigen::Vector3d(1, -0.2, 0).normalized(), box).hit());
  Rng rng = makeRng(7);
  int hits = 0;
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector3d o(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    const Eigen::Vector3d d =
        Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)).normalized();
    const RayInterval i = intersectRayBox(o, d, box);
    // Sample the line densely: inside exactly on [d_min, d_max].
    double lo = INFINITY, hi = -INFINITY;
    for (double t = -4; t <= 4; t += 1e-4)
      if (box.contains(o + t * d)) {
        lo = std::min(lo, t);
        hi = std::max(hi, t);
      }
    if (lo > hi) {
      EXPECT_FALSE(i.hit() && i.d_max - i.d_min > 2e-4);
      continue;
    }
    ++hits;
    EXPECT_NEAR(i.d_min, lo, 2e-4);
    EXPECT_NEAR(i.d_max, hi, 2e-4);
  }
  EXPECT_GT(hits, 20);
}
