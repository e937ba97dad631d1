#pragma once
// What datasets/fixtures/make_robi_tiny.py writes (its docstring), restated for the tests.
#include <Eigen/Geometry>

namespace probgrasp::test::robi_tiny {
constexpr int kWidth = 8, kHeight = 6;
constexpr double kUnitM = 0.03125e-3;
inline int ensensoCounts(int view, int u, int v) {
  return (u == 0 && v == 0) ? 0 : 16000 + 10 * u + 100 * v + (view - 70);
}
inline int gtCounts(int u, int v) { return 16000 + u + v; }
/// Camera of Ensenso view K in world, metres.
inline Eigen::Matrix4d camPose(int view) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (view == 71) {
    m.block<3, 3>(0, 0) = Eigen::Vector3d(1, -1, -1).asDiagonal();
    m.block<3, 1>(0, 3) = Eigen::Vector3d(0, 0, 0.5);
  } else if (view == 72) {
    m.block<3, 3>(0, 0) << 0, 1, 0, 1, 0, 0, 0, 0, -1;
    m.block<3, 1>(0, 3) = Eigen::Vector3d(0.1, 0, 0.48);
  } else {
    const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
    m.block<3, 3>(0, 0) << 1, 0, 0, 0, -c, -s, 0, s, -c;
    m.block<3, 1>(0, 3) = Eigen::Vector3d(0, -0.12, 0.45);
  }
  return m;
}
}  // namespace probgrasp::test::robi_tiny
