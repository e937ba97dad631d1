#pragma once
// An analytic tabletop for the ICP tests: a floor (z = 0) with a dozen spheres of 8-22 mm
// radius (half sunk into it, like parts in a bin), seen from above at about 0.3 m. The
// floor fixes height and tilt, the many sphere flanks the in-plane position and yaw.
#include <cmath>
#include <optional>
#include <vector>

#include "analytic_scenes.hpp"

namespace probgrasp::scenes {

struct Tabletop {
  struct Ball {
    Eigen::Vector3d c;
    double r;
  };
  std::vector<Ball> balls;
  bool floor_only = false;

  Tabletop() {
    for (int i = 0; i < 12; ++i) {
      // a jittered 4 x 3 grid over +-75 mm, deterministic
      const double x = -0.075 + 0.05 * (i % 4) + 0.012 * std::sin(3.1 * i);
      const double y = -0.05 + 0.05 * (i / 4) + 0.012 * std::cos(2.3 * i);
      const double r = 0.008 + 0.014 * (0.5 + 0.5 * std::sin(1.7 * i + 0.4));
      balls.push_back({{x, y, 0.4 * r}, r});
    }
  }

  std::optional<double> operator()(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    std::optional<double> best;
    const auto take = [&](std::optional<double> s) {
      if (s && *s > 0 && (!best || *s < *best)) best = s;
    };
    take(planeHit(Eigen::Vector3d::UnitZ(), 0.0)(o, d));
    if (!floor_only)
      for (const Ball& b : balls) take(sphereHit(b.c, b.r)(o, d));
    return best;
  }

  /// Distance of a world point to the nearest surface (floor or sphere) [m].
  double distance(const Eigen::Vector3d& p) const {
    double d = std::abs(p.z());
    if (!floor_only)
      for (const Ball& b : balls) d = std::min(d, std::abs((p - b.c).norm() - b.r));
    return d;
  }
};

inline Intrinsics tabletopIntrinsics() { return smallIntrinsics(240, 180, 300); }

/// Camera i of a ring above the table: 0.3 m from the centre, 60-75 deg elevation.
inline Transform tabletopView(int i) {
  const double az = 0.7 * i;
  const double el = (60.0 + 15.0 * std::sin(0.9 * i)) * M_PI / 180.0;
  const Eigen::Vector3d target(0, 0, 0.01);
  const Eigen::Vector3d eye =
      target + 0.3 * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  return lookAt(eye, target, Eigen::Vector3d::UnitZ());
}

/// Displaces the camera centre by `dt` and rotates the camera by `angle` about `axis`
/// (world frame, about the camera centre): the pose-error model of the refiner.
inline Transform perturb(const Transform& T, const Eigen::Vector3d& dt, const Eigen::Vector3d& axis, double angle) {
  Transform P = T;
  P.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix() * T.linear();
  P.translation() = T.translation() + dt;
  return P;
}

}  // namespace probgrasp::scenes
