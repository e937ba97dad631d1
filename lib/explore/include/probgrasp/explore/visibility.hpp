#pragma once
// Thesis Alg 4 and eq 65-66: the voxels a view candidate sees. Rays are marched from where
// they enter the volume (the whole volume, for occlusion) in steps of one voxel until the
// first sign change of the normalized distance t; voxels inside the target box with t < 1
// are marked once per candidate. Voxel states (lib/fusion volume.hpp) read as t:
//   measured     t = mu (normalized, in [-1, 1])
//   known-free   t = +1 (mu = NaN: in front of the band; "free voxels outside the band")
//   unknown      t = 0  (W = 0, never observed; unallocated blocks too): marked, never a sign change
// Everything that depends only on the candidate and the grid (Alg 3, the sample range) is
// prepared once (PreparedRay); only the march reads the volume.
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "probgrasp/fusion/volume.hpp"

namespace probgrasp::explore {

/// Where a volume's voxels are: what the prepared rays depend on.
struct GridGeometry {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< corner of voxel (0, 0, 0) [m]
  double voxel_size_m = 0;
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();  ///< voxels per axis
  double truncation_m = 0;                         ///< xi (the default bbox padding)
  static GridGeometry of(const fusion::TsdfVolume& vol);
  Eigen::AlignedBox3d box() const;
  bool operator==(const GridGeometry& o) const;
};

/// The voxels of the target box: those whose centre lies inside the bbox, clipped to the
/// grid; index range [lo, hi) per axis, box-local linear index x + nx (y + ny z).
struct BoxRegion {
  Eigen::Vector3i lo = Eigen::Vector3i::Zero(), hi = Eigen::Vector3i::Zero();
  Eigen::Vector3i size() const { return hi - lo; }
  int64_t voxelCount() const;
  bool contains(const Eigen::Vector3i& ijk) const;
  int64_t local(const Eigen::Vector3i& ijk) const;
  Eigen::Vector3i global(int64_t local) const;
};
BoxRegion boxRegion(const GridGeometry& grid, const Eigen::AlignedBox3d& bbox);

/// A ray of one candidate in grid units (voxel edge = 1, voxel (i,j,k) covers [i, i+1)...):
/// sample s = 0..steps-1 lies at start + s * step_voxels * direction.
struct PreparedRay {
  Eigen::Vector3f start = Eigen::Vector3f::Zero();
  Eigen::Vector3f step = Eigen::Vector3f::Zero();  ///< direction * step length [voxels]
  int steps = 0;
};

/// The cells of the region's voxels [m] (contains every voxel that can be marked).
Eigen::AlignedBox3d regionCells(const GridGeometry& grid, const BoxRegion& box);

/// Alg 3 twice: the ray's interval inside the volume (clipped at d >= 0, the focal point)
/// and inside the region's cells. Samples run from the volume entry to the region exit
/// (beyond it nothing can be marked). nullopt when the ray misses the region: it marks
/// nothing. `direction` must be a unit vector (eq 64).
std::optional<PreparedRay> prepareRay(const GridGeometry& grid, const BoxRegion& box, const Eigen::Vector3d& origin_W,
                                      const Eigen::Vector3d& direction_W, double step_voxels = 1.0);

/// The t class of one voxel (see the header comment): -1 negative, 0 unknown or t = 0,
/// 1 positive inside the band, 2 t >= 1 or known-free. A sign change is class_a * class_b < 0;
/// a voxel is marked when its class is < 2.
int8_t voxelClass(float mu, float W);

/// voxelClass of the voxels of a sub-box of the grid (the part the prepared rays cross),
/// dense (x fastest), built once per planning step so that the march reads one byte per
/// sample instead of the block table and two channels. Samples outside it are skipped.
struct VoxelClassGrid {
  Eigen::Vector3i lo = Eigen::Vector3i::Zero();    ///< first grid voxel held
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();  ///< voxels held per axis
  std::vector<int8_t> cls;
  /// `part` defaults to the whole grid. In parallel over block slices (each byte written by
  /// one task: the same for any thread count).
  static VoxelClassGrid of(const fusion::TsdfVolume& vol, std::optional<BoxRegion> part = std::nullopt);
};

/// The voxel index box [lo, hi) that the samples of `rays` can fall in (clipped to the grid).
BoxRegion rayHull(const GridGeometry& grid, const std::vector<PreparedRay>& rays, const BoxRegion& start);

/// Alg 4 for one ray: marks box voxels in `mask` (box-local, one byte per voxel, 1 = marked).
/// For each voxel marked for the first time adds value[local] to `sum` and 1 to `count`.
/// `value` may be null (then only the mask and the count are updated).
void castRay(const VoxelClassGrid& grid, const BoxRegion& box, const PreparedRay& ray, uint8_t* mask,
             const float* value, double& sum, int64_t& count);

}  // namespace probgrasp::explore
