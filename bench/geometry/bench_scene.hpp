#pragma once
// The renderer benchmark scene, shared by bench_renderer and render_digest: an open bin
// and 40 procedural parts (spheres, superquadrics, gears, hex screws), 105k triangles,
// seen from 0.85 m at 30 deg off vertical.
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "probgrasp/core/look_at.hpp"
#include "probgrasp/geometry/procedural.hpp"
#include "probgrasp/geometry/renderer.hpp"

namespace probgrasp::geometry::bench {

struct BinScene {
  std::vector<std::unique_ptr<TriangleMesh>> meshes;
  std::vector<RenderMesh> placed;
};

inline const BinScene& binScene() {
  static const BinScene scene = [] {
    BinScene s;
    auto keep = [&](TriangleMesh m) {
      s.meshes.push_back(std::make_unique<TriangleMesh>(std::move(m)));
      return s.meshes.back().get();
    };
    const TriangleMesh* bin = keep(makeBin({0.6, 0.4, 0.25}, 0.01));
    s.placed.push_back({bin, Transform::Identity(), -1, 0});
    const TriangleMesh* kinds[4] = {
        keep(makeSphere(0.03, 4)), keep(makeSuperquadric({0.04, 0.025, 0.02}, 0.4, 0.6, 64)),
        keep(makeGear(0.03, 0.036, 0.012, 16, 0.008)), keep(makeHexScrew(0.013, 0.006, 0.004, 0.04, 32))};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> x(-0.25, 0.25), y(-0.15, 0.15), z(0.03, 0.15), a(-3.1, 3.1);
    for (int i = 0; i < 40; ++i) {
      Transform T = Transform::Identity();
      T.linear() =
          (Eigen::AngleAxisd(a(rng), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a(rng), Eigen::Vector3d::UnitX()))
              .toRotationMatrix();
      T.translation() = Eigen::Vector3d(x(rng), y(rng), z(rng));
      s.placed.push_back({kinds[i % 4], T, i + 1, i % 3});
    }
    return s;
  }();
  return scene;
}

/// 0 = 640x480 (f = 600 px), 1 = 1280x1024 (f = 1200 px); centred principal point.
inline Intrinsics benchCamera(int resolution) {
  Intrinsics k;
  k.width = resolution == 0 ? 640 : 1280;
  k.height = resolution == 0 ? 480 : 1024;
  k.fx = k.fy = resolution == 0 ? 600 : 1200;
  k.cx = (k.width - 1) / 2.0;
  k.cy = (k.height - 1) / 2.0;
  return k;
}

/// `distance_m` from a point 5 cm above the bin floor, `tilt_rad` off vertical, turned by
/// `azimuth_rad` about the vertical, looking at that point (the benchmark view is
/// 0.85 m, 0.52 rad, azimuth 0).
inline Transform lookAtBin(double distance_m = 0.85, double tilt_rad = 0.52, double azimuth_rad = 0.0) {
  const Eigen::Vector3d target(0, 0, 0.05);
  const Eigen::Vector3d eye =
      target + distance_m * Eigen::Vector3d(std::sin(azimuth_rad) * std::sin(tilt_rad),
                                            -std::cos(azimuth_rad) * std::sin(tilt_rad), std::cos(tilt_rad));
  return lookAt(eye, target);
}

}  // namespace probgrasp::geometry::bench
