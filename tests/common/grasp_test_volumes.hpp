#pragma once
// Volumes filled by hand with an analytic signed distance for the grasp tests (no fusion):
// mu = sdf / xi inside the truncation band, the weight W from a callback, voxels in front
// of the band marked known-free (NaN, note 1) and voxels behind it left unknown, as the
// proposed integrator leaves them. Shared with the pose-resolution tests (part B).
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/stats/fc_lut.hpp"

namespace probgrasp::grasp::testvol {

using Sdf = std::function<double(const Eigen::Vector3d&)>;
using WeightFn = std::function<float(const Eigen::Vector3i&, const Eigen::Vector3d&)>;

/// A sparse 4-channel (proposed layout) volume over `box` with voxel size `vs` and
/// truncation `xi` [m].
inline fusion::TsdfVolume makeVolume(const Eigen::AlignedBox3d& box, double vs, double xi) {
  return fusion::TsdfVolume(box, vs, xi, {0.f, 0.f, 0.f, 0.f}, 1e9, false);
}

struct FillOptions {
  bool mark_free = true;     ///< voxels with sdf > xi become known-free (NaN)
  bool fill_inside = false;  ///< voxels with sdf < -xi get mu = -1 and the weight (else unknown)
};

/// Writes every voxel of the grid from `sdf` [m] (positive outside the object).
inline void fill(fusion::TsdfVolume& vol, const Sdf& sdf, const WeightFn& weight, const FillOptions& o = {}) {
  const Eigen::Vector3i dims = vol.voxelDims();
  const double xi = vol.truncation();
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x) {
        const Eigen::Vector3i ijk(x, y, z);
        const Eigen::Vector3d c = vol.voxelCenter(ijk);
        const double d = sdf(c);
        fusion::VoxelValue v;
        if (std::abs(d) <= xi) {
          v.mu = static_cast<float>(d / xi);
          v.W = weight(ijk, c);
        } else if (d > xi) {
          if (!o.mark_free) continue;
          v.mu = std::numeric_limits<float>::quiet_NaN();
          v.W = 0;
        } else {
          if (!o.fill_inside) continue;
          v.mu = -1.f;
          v.W = weight(ijk, c);
        }
        vol.setVoxel(ijk, v);
      }
}

inline WeightFn constantWeight(float w) {
  return [w](const Eigen::Vector3i&, const Eigen::Vector3d&) { return w; };
}

/// Signed distance of a plane through `point` with outward unit normal `n`.
inline Sdf planeSdf(const Eigen::Vector3d& point, const Eigen::Vector3d& n) {
  const Eigen::Vector3d u = n.normalized();
  return [point, u](const Eigen::Vector3d& p) { return u.dot(p - point); };
}

inline Sdf sphereSdf(const Eigen::Vector3d& c, double r) {
  return [c, r](const Eigen::Vector3d& p) { return (p - c).norm() - r; };
}

/// Exact signed distance of an axis-aligned box (centre c, half sizes h).
inline Sdf boxSdf(const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
  return [c, h](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  };
}

/// Upright cylinder (axis z through c, radius r, half height hh).
inline Sdf cylinderSdf(const Eigen::Vector3d& c, double r, double hh) {
  return [c, r, hh](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - c;
    const Eigen::Vector2d q(std::hypot(d.x(), d.y()) - r, std::abs(d.z()) - hh);
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  };
}

/// Fusion parameters for hand-filled volumes: proposed variant, sigma threshold set so
/// that W > 1 / sigma_thr^2 passes.
inline fusion::FusionParams handParams(const fusion::TsdfVolume& vol, double sigma_thr = 0.5) {
  fusion::FusionParams fp;
  fp.variant = fusion::Variant::Proposed;
  fp.voxel_size_m = vol.voxelSize();
  fp.truncation_m = vol.truncation();
  fp.sigma_threshold = sigma_thr;
  return fp;
}

/// A force-closure table with fewer trials than the default (the shape matters here, not
/// the last digit); built once per process.
inline const stats::FcLut& testLut() {
  static const stats::FcLut lut = [] {
    stats::FcLutParams p;
    p.trials = 4000;
    return stats::FcLut::build(p);
  }();
  return lut;
}

}  // namespace probgrasp::grasp::testvol
