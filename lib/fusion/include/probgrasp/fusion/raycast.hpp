#pragma once
// Ray casting of a fused volume into depth and normal images (issue 3 item 4): for ICP
// refinement and for checking a reconstruction against a held-out frame.
#include "probgrasp/core/image.hpp"
#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/transform.hpp"
#include "probgrasp/fusion/volume.hpp"

namespace probgrasp::fusion {

struct RaycastParams {
  double min_depth_m = 0.05;
  double max_depth_m = 3.0;
  double min_weight = 0.0;   ///< voxels with W <= this count as not measured
  double step_voxels = 0.5;  ///< march step inside allocated blocks [voxels]
  /// In front of the surface (mu > 0) step on by mu * truncation less one voxel when that is
  /// longer than step_voxels (KinectFusion's ray skipping: |sdf| >= mu * truncation up to the
  /// interpolation error). Off by default: the fixed lattice of the plain march.
  bool skip_free_space = false;
  /// Optional per-pixel window of the march [m], two images of the cast's size: the ray of
  /// (u, v) marches [max(min_depth_m, near(u, v)), min(max_depth_m, far(u, v))], its lattice
  /// starting at the near end, and its hit is the first + to - crossing of consecutive valid
  /// samples there (the plain hit up to the sampling, unless the lattice's phase misses a
  /// thin band); a pixel with far <= 0 is not cast.
  /// Frame-to-model tracking casts only where, and as deep as, the incoming frame can pair
  /// (a surface in front of the window would pair with nothing). Null: the whole range.
  const DepthImage* near_image = nullptr;
  const DepthImage* far_image = nullptr;
};

struct RaycastResult {
  DepthImage depth;     ///< z along the optical axis [m]; 0 = no surface hit
  NormalImage normals;  ///< unit TSDF gradient in the camera frame (zero where no hit)
  size_t hits = 0;
};

/// Marches each pixel's ray (skipping unallocated blocks) to the first + to - zero crossing
/// of the trilinearly interpolated TSDF (all 8 voxels measured), interpolating linearly
/// between the two samples. Deterministic and parallel over rows.
RaycastResult raycast(const TsdfVolume& vol, const Intrinsics& k, const Transform& T_W_C, const RaycastParams& p = {});

}  // namespace probgrasp::fusion
