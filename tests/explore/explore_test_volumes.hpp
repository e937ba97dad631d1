#pragma once
// A half-observed box for the planner tests and the bench: the Table 9 grid (0.3 m cube,
// 80^3 voxels of 3.75 mm, xi = 3 voxels, proposed-variant channels) around a 6 x 6 x 12 cm
// box standing on a table (top z = 0), "seen" by a parallel projection from 45 deg above
// the side `seen_from` (+1: from +x). Voxels in the shadow of the box's inside (deeper than
// the band: a ray from the voxel towards the camera meets it) are unknown, as are the box's
// and the table's insides; elsewhere the band |sdf| < xi is measured (mu = sdf / xi, W = 5)
// and the space in front of it free.
#include <algorithm>
#include <cmath>
#include <limits>

#include "probgrasp/explore/candidates.hpp"
#include "probgrasp/fusion/volume.hpp"

namespace probgrasp::explore_test {

inline constexpr double kVoxel = 0.00375, kXi = 0.01125;
inline constexpr double kHalf[3] = {0.03, 0.03, 0.06};

inline Eigen::AlignedBox3d objectBox(double cx) {
  return {Eigen::Vector3d(cx - kHalf[0], -kHalf[1], 0.0), Eigen::Vector3d(cx + kHalf[0], kHalf[1], 2 * kHalf[2])};
}

inline double sceneSdf(const Eigen::Vector3d& p, double cx) {
  const double q[3] = {std::abs(p.x() - cx) - kHalf[0], std::abs(p.y()) - kHalf[1],
                       std::abs(p.z() - kHalf[2]) - kHalf[2]};
  const double out =
      std::sqrt(std::pow(std::max(q[0], 0.0), 2) + std::pow(std::max(q[1], 0.0), 2) + std::pow(std::max(q[2], 0.0), 2));
  const double in = std::min(std::max(q[0], std::max(q[1], q[2])), 0.0);
  return std::min(out + in, p.z());
}

/// Whether p + t d, t >= 0, meets the box (slab test).
inline bool rayMeetsBox(const Eigen::Vector3d& p, const Eigen::Vector3d& d, const Eigen::AlignedBox3d& b) {
  double t0 = 0, t1 = 1e9;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (p[a] < b.min()[a] || p[a] > b.max()[a]) return false;
      continue;
    }
    double lo = (b.min()[a] - p[a]) / d[a], hi = (b.max()[a] - p[a]) / d[a];
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo);
    t1 = std::min(t1, hi);
  }
  return t0 <= t1;
}

inline Eigen::Vector3d seenDirection(int seen_from) {
  return Eigen::Vector3d(seen_from * std::sqrt(0.5), 0.0, std::sqrt(0.5));
}

inline fusion::TsdfVolume halfObservedBox(double cx, int seen_from) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(cx - 0.15, -0.15, -0.03), Eigen::Vector3d(cx + 0.15, 0.15, 0.27));
  fusion::TsdfVolume vol(box, kVoxel, kXi, {0.f, 0.f, 0.81f, 0.0375f}, 1e9, /*dense=*/true);
  const Eigen::Vector3i n = vol.voxelDims();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x) {
        const Eigen::Vector3d p = vol.voxelCenter({x, y, z});
        const double sdf = sceneSdf(p, cx);
        const Eigen::AlignedBox3d inner(objectBox(cx).min().array() + kXi, objectBox(cx).max().array() - kXi);
        const bool shadow = p.z() < -kXi || rayMeetsBox(p, seenDirection(seen_from), inner);
        fusion::VoxelValue v{0.f, 0.f, 0.81f, 0.0375f};  // unknown
        if (!shadow && sdf >= kXi)
          v.mu = nan;                      // free
        else if (!shadow && sdf > -kXi) {  // the measured band
          v.mu = static_cast<float>(sdf / kXi);
          v.W = 5.f;
        }
        vol.setVoxel({x, y, z}, v);
      }
  vol.metadata["variant"] = "proposed";
  return vol;
}

/// The camera that "saw" the volume: 0.4 m from the box centre on the seen side, 45 deg up.
inline Transform seeingCamera(double cx, int seen_from) {
  return explore::candidatePose(objectBox(cx).center(), 3.14159265358979323846 / 4,
                                seen_from > 0 ? 0.0 : 3.14159265358979323846, 0.4);
}

}  // namespace probgrasp::explore_test
