#pragma once
// The block-sparse volume as dense per-channel grids over its whole box, for tools that
// want arrays (NumPy, `fuse --out-npz`): voxel (i, j, k) at flat index (i * ny + j) * nz + k
// (NumPy C order of an (nx, ny, nz) array, x slowest), centre origin + (ijk + 0.5) * h.
// Voxels of unallocated blocks hold the channel's initial value (unknown: W = 0).
#include <vector>

#include "probgrasp/fusion/volume.hpp"

namespace probgrasp::fusion {

/// Channel `c` (0 mu, 1 W, 2 tau^2, 3 v; see volume.hpp) over the grid. Throws UsageError
/// for a channel the volume does not have, DataError when the dense copy would exceed the
/// volume's memory limit.
std::vector<float> denseChannel(const TsdfVolume& vol, int c);

/// sigma_i = sqrt(1 / W_i) per voxel (the estimation standard deviation of note 5, in the
/// variant's distance unit: normalized by xi for the TSDF variants); +inf where W_i <= 0.
std::vector<float> sigmaFromWeights(const std::vector<float>& W);

}  // namespace probgrasp::fusion
