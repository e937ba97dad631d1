// core/look_at.hpp against the closed form of a camera on a sphere: at elevation e and
// azimuth phi around the target, z = -(cos e cos phi, cos e sin phi, sin e),
// x = (-sin phi, cos phi, 0), y = z x x = (sin e cos phi, sin e sin phi, -cos e).
#include <cmath>

#include <gtest/gtest.h>

#include "probgrasp/core/look_at.hpp"

namespace probgrasp {
namespace {

TEST(LookAt, IsTheClosedFormOnASphere) {
  const Eigen::Vector3d target(0.1, -0.2, 0.05);
  for (double e : {-1.2, -0.3, 0.0, 0.4, 1.0, 1.5}) {
    for (double phi : {-2.9, -1.0, 0.0, 0.7, 2.0, 3.1}) {
      const double r = 0.6;
      const Eigen::Vector3d d(std::cos(e) * std::cos(phi), std::cos(e) * std::sin(phi), std::sin(e));
      const Eigen::Vector3d eye = target + r * d;
      const Eigen::Vector3d x(-std::sin(phi), std::cos(phi), 0.0);
      const Eigen::Vector3d y(std::sin(e) * std::cos(phi), std::sin(e) * std::sin(phi), -std::cos(e));
      for (const Transform& T : {lookAt(eye, target), lookAtWithXAxis(eye, target, azimuthXAxis(phi))}) {
        EXPECT_LT((T.linear().col(0) - x).norm(), 1e-12) << e << " " << phi;
        EXPECT_LT((T.linear().col(1) - y).norm(), 1e-12) << e << " " << phi;
        EXPECT_LT((T.linear().col(2) + d).norm(), 1e-12) << e << " " << phi;
        EXPECT_EQ(T.translation(), eye);
        // A rotation, and the target on the optical axis at distance r.
        EXPECT_LT((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
        EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
        const Eigen::Vector3d p_C = T.inverse() * target;
        EXPECT_NEAR(p_C.x(), 0.0, 1e-12);
        EXPECT_NEAR(p_C.y(), 0.0, 1e-12);
        EXPECT_NEAR(p_C.z(), r, 1e-12);
      }
    }
  }
}

TEST(LookAt, ImageUpIsWorldUpAndStraightDownIsDefined) {
  // Horizontal view along +x: image x = -y_W (right), image y = -z_W (down).
  const Transform T = lookAt({0, 0, 0}, {2, 0, 0});
  EXPECT_LT((T.linear().col(0) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-15);
  EXPECT_LT((T.linear().col(1) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-15);
  // Straight down: x falls back to world x, y = z x x = -y_W.
  const Transform D = lookAt({0.3, 0.2, 1.0}, {0.3, 0.2, 0.0});
  EXPECT_EQ(D.linear().col(0), Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(D.linear().col(1), Eigen::Vector3d(0, -1, 0));
  EXPECT_EQ(D.linear().col(2), Eigen::Vector3d(0, 0, -1));
  // The azimuth axis is defined there too: phi = 90 deg gives x = -x_W.
  const Transform A = lookAtWithXAxis({0, 0, 1}, {0, 0, 0}, azimuthXAxis(M_PI / 2));
  EXPECT_LT((A.linear().col(0) - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((A.linear().col(1) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
}

}  // namespace
}  // namespace probgrasp
