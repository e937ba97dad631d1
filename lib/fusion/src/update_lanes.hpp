#pragma once
// Private to the voxel loop: the block kernels of update_lanes_kernel.hpp behind plain
// function pointers, one per instruction set (update_kernels.cpp: scalar and SSE2 and the
// choice; update_avx2.cpp: AVX2). Plain types only: this header is also compiled for AVX2.
#include <cstdint>

#include "probgrasp/core/cpu_dispatch.hpp"

namespace probgrasp::fusion::detail {

inline constexpr int kRowVoxels = 8;  ///< = kBlockSide (volume.hpp), checked in update_kernels.cpp

/// The inputs of one block row's 8 voxels: psi = z_measured - z_voxel [m] and the pixel's
/// normalized sensor variance (1 where unused), `use` = all bits set for a voxel that gets a
/// measurement (it projects onto a valid pixel, psi >= -xi and, where needed, sigma^2 > 0).
struct alignas(32) RowMeasurements {
  float psi[kRowVoxels];
  float sigma_sq[kRowVoxels];
  uint32_t use[kRowVoxels];
};

/// Per-frame constants of the updates.
struct UpdateConstants {
  float inv_xi;  ///< 1 / truncation [1/m]
  float tau0;    ///< tau0^2 (proposed prior, normalized units)
  float v0;      ///< v0 (proposed prior)
};

/// What the voxel loop needs of a frame (camera frame C, float).
struct FrameJob {
  float dx[3], dy[3], dz[3];  ///< R_C_W times the voxel size: one voxel step along x, y, z
  float fx, fy, cx, cy;
  int width, height;      ///< width * height < 2^31
  const float* depth;     ///< [m], 0 = invalid
  const float* sigma_sq;  ///< normalized sensor variance (NaN = rejected); unused by some variants
  float xi;               ///< truncation [m]
  UpdateConstants k;
};

/// One block: its channels (mu, W [, tau^2, v]) and the camera-frame centre of voxel (0, 0, 0).
struct BlockJob {
  float* ch[4];
  float c0[3];
};

/// The variants with a lane kernel (the Bylow ones use the scalar update per voxel).
enum class LaneVariant { Proposed, SensorModel, Traditional };

/// Projects, gathers and updates the 512 voxels of a block (eq 23-25 and the variant's update).
using BlockKernel = void (*)(const FrameJob& f, const BlockJob& b);
/// Updates the 8 voxels of one block row from given measurements (ch + base: the row's first voxel).
using RowKernel = void (*)(float* const* ch, int base, const RowMeasurements& m, const UpdateConstants& k);

struct UpdateKernels {
  BlockKernel block;
  RowKernel row;
};

#if PROBGRASP_SIMD_AVX2_TU
UpdateKernels updateKernelsAvx2(LaneVariant v);
#endif

}  // namespace probgrasp::fusion::detail
