#pragma once
// Private to contacts*.cpp: the zero crossings of a volume with their Gaussian gradient
// (eq 91-94) before the filters of eq 95-96, and the mesh neighbourhood of eq 96.
#include <algorithm>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/grasp/contacts.hpp"

namespace probgrasp::grasp::detail {

/// Per-voxel acceptance of the variant's extraction threshold (the rule of
/// fusion::extractSurface: sigma_i < sigma_thr, i.e. W > 1 / sigma_thr^2, or W >= W_thr).
struct ThresholdRule {
  double w_min = 0;
  bool strict = true;
  bool accept(float W) const { return strict ? double(W) > w_min : double(W) >= w_min; }
  static ThresholdRule of(const fusion::FusionParams& fp, bool apply);
};

struct Crossing {
  Contact contact;      ///< position, gradient and variance filled; normal when usable
  bool usable = false;  ///< the gradient exists (eq 91 has a neighbour per axis) and is non-zero
};

/// Zero crossings inside `box` in the canonical order of fusion::extractSurface (blocks
/// by coordinate, voxels z, y, x, axes x, y, z). Parallel over blocks, deterministic.
std::vector<Crossing> findCrossings(const fusion::TsdfVolume& vol, const ThresholdRule& rule,
                                    const Eigen::AlignedBox3d& box);

/// Eq 96 over the usable crossings: min_cos[i] = the smallest cos(g_i, g_j) over the usable
/// crossings j that share a marching-cubes triangle with i, has_neighbour[i] whether there
/// is any. Triangles come from fusion::extractMesh run on a copy of the voxels around the
/// crossings (a cube's triangulation depends only on its 8 corners, so the copy gives the
/// same triangles there as the whole volume).
struct NeighbourAngles {
  std::vector<double> min_cos;
  std::vector<char> has_neighbour;
  /// Crossings i and j share a triangle edge (indices < 0 or i == j: nothing to record).
  void link(std::int64_t i, std::int64_t j, const std::vector<Crossing>& crossings) {
    if (i < 0 || j < 0 || i == j) return;
    const double cs = crossings[size_t(i)].contact.normal.dot(crossings[size_t(j)].contact.normal);
    for (const std::int64_t m : {i, j}) {
      min_cos[size_t(m)] = std::min(min_cos[size_t(m)], cs);
      has_neighbour[size_t(m)] = 1;
    }
  }
};
NeighbourAngles meshNeighbourAngles(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp, bool apply_threshold,
                                    const std::vector<Crossing>& crossings);
/// The same pairs from the marching-cubes case table directly (no mesh; the default).
NeighbourAngles meshNeighbourAnglesFromCases(const fusion::TsdfVolume& vol, const fusion::FusionParams& fp,
                                             bool apply_threshold, const std::vector<Crossing>& crossings);

}  // namespace probgrasp::grasp::detail
