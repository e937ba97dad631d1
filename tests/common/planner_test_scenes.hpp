#pragma once
// Scenes for the pose-resolution and planner tests: volumes written voxel by voxel from an
// analytic signed distance (no fusion involved), and boxes / tables as signed distances.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/core/depth_frame.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/look_at.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/geometry/procedural.hpp"
#include "probgrasp/geometry/renderer.hpp"
#include "probgrasp/sensor/noise_model.hpp"

#include "probgrasp/stats/fc_lut.hpp"
#include "simulation_fusion.hpp"

namespace probgrasp::grasp_test {

/// Signed distance [m] to an axis-aligned box (negative inside), exact.
inline double boxSdf(const Eigen::Vector3d& p, const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
  const Eigen::Vector3d q = (p - centre).cwiseAbs() - half;
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(q.maxCoeff(), 0.0);
  return outside + inside;
}

/// Signed distance [m] to an upright cylinder (axis z through `base`, bottom at base.z()).
inline double cylinderSdf(const Eigen::Vector3d& p, const Eigen::Vector3d& base, double radius, double height) {
  const double qr = (p - base).head<2>().norm() - radius;
  const double qz = std::abs(p.z() - base.z() - height / 2) - height / 2;
  return std::min(std::max(qr, qz), 0.0) + std::hypot(std::max(qr, 0.0), std::max(qz, 0.0));
}

/// A table top at z = `top` filling everything below (negative under it).
inline double tableSdf(const Eigen::Vector3d& p, double top) { return p.z() - top; }

/// Dense 2-channel volume over `box` whose every voxel is measured (weight W) with
/// mu = clamp(sdf(centre) / xi, -1, 1).
inline std::unique_ptr<fusion::TsdfVolume> analyticVolume(const Eigen::AlignedBox3d& box, double voxel_m,
                                                          double truncation_m,
                                                          const std::function<double(const Eigen::Vector3d&)>& sdf,
                                                          float W = 1.f) {
  auto vol = std::make_unique<fusion::TsdfVolume>(box, voxel_m, truncation_m, std::vector<float>{0.f, 0.f}, 1e10, true);
  const Eigen::Vector3i n = vol->voxelDims();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const Eigen::Vector3i ijk(i, j, k);
        fusion::VoxelValue v;
        v.mu = static_cast<float>(std::clamp(sdf(vol->voxelCenter(ijk)) / truncation_m, -1.0, 1.0));
        v.W = W;
        vol->setVoxel(ijk, v);
      }
  return vol;
}

/// Marks the voxels whose centres lie in `region` unknown (W = 0, mu = 0).
inline void markUnknown(fusion::TsdfVolume& vol, const Eigen::AlignedBox3d& region) {
  const Eigen::Vector3i n = vol.voxelDims();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const Eigen::Vector3i ijk(i, j, k);
        if (region.contains(vol.voxelCenter(ijk))) vol.setVoxel(ijk, fusion::VoxelValue{0.f, 0.f, 0.f, 0.f});
      }
}

/// A writable copy of a volume (voxel by voxel; the tests edit copies of fused volumes).
inline std::unique_ptr<fusion::TsdfVolume> copyVolume(const fusion::TsdfVolume& v) {
  auto out = std::make_unique<fusion::TsdfVolume>(v.box(), v.voxelSize(), v.truncation(), v.initialValues(),
                                                  v.memoryLimitBytes(), v.dense());
  const Eigen::Vector3i n = v.voxelDims();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        if (const auto x = v.voxel({i, j, k})) out->setVoxel({i, j, k}, *x);
  out->metadata = v.metadata;
  return out;
}

/// The planner tests' force-closure table: coarser than the default (same axes and friction
/// angle), built once per process, so the tests stay fast.
inline const stats::FcLut& coarseLut() {
  static const stats::FcLut t = [] {
    stats::FcLutParams p;
    p.n_angle = 46;
    p.n_ratio = 100;
    p.trials = 20000;
    return stats::FcLut::build(p);
  }();
  return t;
}

// ---- noise-free synthetic fusion at the simulation settings (Table 9, note 18) ----

/// An object on a table (top at z = 0) in the 0.3 m simulation cube around the origin:
/// fused (integrator) or written from a signed distance (analytic).
struct FusedScene {
  std::unique_ptr<fusion::Integrator> integrator;
  std::unique_ptr<fusion::TsdfVolume> analytic;
  fusion::FusionParams params;
  const fusion::TsdfVolume& volume() const { return analytic ? *analytic : integrator->volume(); }
};

/// The simulation fusion parameters of configs/fusion/simulation.yaml (3.75 mm voxels, 80 per
/// 0.3 m side, 3-voxel truncation, tau0 = 0.9, v0 = 0.0375, D435 model, dense), proposed, in
/// the simulation cube around the origin.
inline fusion::FusionParams simulationParams() {
  fusion::FusionParams fp = test_support::simulationFusionParams();
  fp.variant = fusion::Variant::Proposed;
  fp.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.15, -0.15, -0.03), Eigen::Vector3d(0.15, 0.15, 0.27));
  return fp;
}

/// The simulation cube written from `sdf` with every voxel measured at W = 1000 (a
/// well-observed surface: ||mu_g|| / sigma_m is above the LUT's grid), extraction
/// threshold sigma < 0.5 (normalized).
inline FusedScene analyticScene(const std::function<double(const Eigen::Vector3d&)>& sdf) {
  FusedScene s;
  s.params = simulationParams();
  s.params.sigma_threshold = 0.5;
  s.analytic = analyticVolume(*s.params.bounds, s.params.voxel_size_m, s.params.truncation_m, sdf, 1000.f);
  return s;
}

/// The renderer of the fused test scenes: `object` (placed by T_W_O) on a 0.6 m table plane at z = 0.
inline void addTableAndObject(geometry::Renderer& r, const TriangleMesh& object, const Transform& T_W_O) {
  static const TriangleMesh table = geometry::makePlane(0.6);
  r.add({&table, Transform::Identity(), -1, 0});
  r.add({&object, T_W_O, 1, 0});
  r.build();
}

/// The small camera of the fused test scenes (320 x 240, f = 300 px).
inline Intrinsics sceneIntrinsics() {
  Intrinsics k;
  k.width = 320;
  k.height = 240;
  k.fx = k.fy = 300;
  k.cx = 159.5;
  k.cy = 119.5;
  return k;
}

/// A ring camera 0.45 m from (0, 0, 0.04), looking at it, at elevation and azimuth [rad].
inline Transform ringCamera(double elevation_rad, double azimuth_rad) {
  const Eigen::Vector3d target(0, 0, 0.04);
  const double el = elevation_rad, az = azimuth_rad;
  const Eigen::Vector3d eye =
      target + 0.45 * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  return lookAt(eye, target);
}

/// Renders `object` (placed by T_W_O) standing on a 0.6 m table plane at z = 0 from rings
/// of `views_per_ring` cameras 0.45 m from (0, 0, 0.04) at each of `elevations_deg`,
/// azimuths spread over [az0, az0 + span), and fuses the exact depth (no noise).
inline FusedScene fuseObject(const TriangleMesh& object, const Transform& T_W_O, int views_per_ring = 12,
                             std::vector<double> elevations_deg = {25, 55}, double az0_deg = 0, double span_deg = 360) {
  geometry::Renderer r;
  addTableAndObject(r, object, T_W_O);
  const Intrinsics k = sceneIntrinsics();
  FusedScene s;
  s.params = simulationParams();
  const auto noise = sensor::makeNoiseModel(s.params.sensor);
  s.integrator = fusion::makeIntegrator(s.params, *noise);
  int index = 0;
  for (double elevation : elevations_deg)
    for (int v = 0; v < views_per_ring; ++v) {
      DepthFrame f;
      f.index = index++;
      f.T_W_C = ringCamera(elevation * M_PI / 180, (az0_deg + span_deg * v / views_per_ring) * M_PI / 180);
      f.depth = r.render(k, f.T_W_C, 2.0).depth;
      s.integrator->integrate(f, k);
    }
  s.params = s.integrator->params();
  return s;
}

}  // namespace probgrasp::grasp_test
