#pragma once
// Synthetic hand-eye views with known ground truth, for the calib tests.
#include <random>
#include <vector>

#include "probgrasp/calib/handeye.hpp"
#include "probgrasp/calib/target.hpp"
#include "probgrasp/core/random.hpp"

namespace probgrasp::calib::test {

inline Intrinsics testIntrinsics() {
  Intrinsics k;
  k.width = 640, k.height = 480, k.fx = 550, k.fy = 550, k.cx = 320, k.cy = 240;
  return k;
}

/// Camera at `eye` looking at `at` (z forward, y roughly down), rolled by `roll` [rad].
inline Transform lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& at, double roll) {
  const Eigen::Vector3d z = (at - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Transform t = Transform::Identity();
  t.linear().col(0) = x, t.linear().col(1) = y, t.linear().col(2) = z;
  t.linear() = t.linear() * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = eye;
  return t;
}

inline Transform groundTruthX() {  // a wrist camera: 8 cm out, 5 cm down, rotated
  Transform x = Transform::Identity();
  x.linear() =
      (Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  x.translation() = Eigen::Vector3d(0.08, -0.02, 0.05);
  return x;
}

/// Views of a 10x10 grid (0.0254 m) from `n` camera poses around it; image points get
/// N(0, noise_px^2) noise. Eye-in-hand: target fixed in base at Y; eye-to-hand: camera
/// fixed in base at X, target on the flange at Y.
inline std::vector<HandEyeObservation> makeViews(HandEyeMode mode, const Transform& X, const Transform& Y, int n,
                                                 double noise_px, std::uint64_t seed) {
  auto rng = makeRng(seed, 0);
  const auto k = testIntrinsics();
  TargetSpec spec = parseTargetSpec("mcircles:10x10:0.0254");
  const auto model = targetPoints(spec);
  const Eigen::Vector3d centre(0.1143, 0.1143, 0);  // grid centre in the target frame
  std::vector<HandEyeObservation> views;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n, tilt = 0.35 + 0.25 * (i % 3);
    const Eigen::Vector3d eye =
        centre + 0.55 * Eigen::Vector3d(std::sin(tilt) * std::cos(a), std::sin(tilt) * std::sin(a), std::cos(tilt));
    const Transform T_T_C = lookAt(eye, centre, 0.4 * std::sin(3.0 * a));
    const Transform T_C_T = T_T_C.inverse();
    HandEyeObservation v;
    v.source = "view" + std::to_string(i);
    // T_C_T = X^-1 M Y  =>  M = X T_C_T Y^-1.
    const Transform M = X * T_C_T * Y.inverse();
    v.T_B_E = mode == HandEyeMode::EyeInHand ? Transform(M.inverse()) : M;
    for (const auto& p : model) {
      const Eigen::Vector3d c = T_C_T * p;
      Eigen::Vector2d uv(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
      uv += noise_px * Eigen::Vector2d(standardNormal(rng), standardNormal(rng));
      v.image_points.push_back(uv);
      v.object_points.push_back(p);
    }
    views.push_back(v);
  }
  return views;
}

/// Views from `n` seeded random camera poses on a cap around the grid (0.45-0.65 m, tilt
/// 15-50 deg, any azimuth, roll +-0.5 rad): unlike makeViews, no symmetry for any n.
inline std::vector<HandEyeObservation> makeRandomViews(const Transform& X, const Transform& Y, int n, double noise_px,
                                                       std::uint64_t seed) {
  auto rng = makeRng(seed, 3);
  const auto k = testIntrinsics();
  const auto model = targetPoints(parseTargetSpec("mcircles:10x10:0.0254"));
  const Eigen::Vector3d centre(0.1143, 0.1143, 0);
  std::vector<HandEyeObservation> views;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * (i + uniform01(rng)) / n, tilt = uniform(rng, 0.26, 0.87);
    const double dist = uniform(rng, 0.45, 0.65), roll = uniform(rng, -0.5, 0.5);
    const Eigen::Vector3d eye =
        centre + dist * Eigen::Vector3d(std::sin(tilt) * std::cos(a), std::sin(tilt) * std::sin(a), std::cos(tilt));
    const Transform T_C_T = lookAt(eye, centre, roll).inverse();
    HandEyeObservation v;
    v.source = "view" + std::to_string(i);
    v.T_B_E = Transform(X * T_C_T * Y.inverse()).inverse();  // eye-in-hand: T_C_T = X^-1 T_B_E^-1 Y
    for (const auto& p : model) {
      const Eigen::Vector3d c = T_C_T * p;
      v.image_points.push_back(Eigen::Vector2d(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy) +
                               noise_px * Eigen::Vector2d(standardNormal(rng), standardNormal(rng)));
      v.object_points.push_back(p);
    }
    views.push_back(v);
  }
  return views;
}

/// Robot pose error: each reported flange pose T_B_E becomes T_B_E * D with D a rotation
/// about a random axis by N(0, sigma_rad^2) per axis and a N(0, sigma_m^2) per-axis shift
/// (in the flange frame; what repeatability / kinematic error does to the reported pose).
inline void perturbRobotPoses(std::vector<HandEyeObservation>& views, double sigma_m, double sigma_rad,
                              std::uint64_t seed) {
  auto rng = makeRng(seed, 7);
  for (auto& v : views) {
    const Eigen::Vector3d r(standardNormal(rng), standardNormal(rng), standardNormal(rng));
    const Eigen::Vector3d t(standardNormal(rng), standardNormal(rng), standardNormal(rng));
    Transform d = Transform::Identity();
    const Eigen::Vector3d rv = sigma_rad * r;
    if (rv.norm() > 0) d.linear() = Eigen::AngleAxisd(rv.norm(), rv.normalized()).toRotationMatrix();
    d.translation() = sigma_m * t;
    v.T_B_E = v.T_B_E * d;
  }
}

}  // namespace probgrasp::calib::test
