// The voxel-loop kernels of proposed, sensor-model and traditional compiled for AVX2 (one
// 8-voxel block row per instruction), chosen at run time by updateKernels() when the CPU
// has AVX2. Only plain headers and templates over the lane types here (core/simd_lanes.hpp).
#include "probgrasp/core/simd_avx2_target.hpp"

#if PROBGRASP_SIMD_AVX2_TU
#include "update_lanes_kernel.hpp"

namespace probgrasp::fusion::detail {

UpdateKernels updateKernelsAvx2(LaneVariant v) {
  switch (v) {
    case LaneVariant::Proposed:
      return laneKernels<simd::Avx2, LaneVariant::Proposed>();
    case LaneVariant::SensorModel:
      return laneKernels<simd::Avx2, LaneVariant::SensorModel>();
    case LaneVariant::Traditional:
      break;
  }
  return laneKernels<simd::Avx2, LaneVariant::Traditional>();
}

}  // namespace probgrasp::fusion::detail
#endif
