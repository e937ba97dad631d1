// The band-box kernels compiled for AVX2 (4 doubles per instruction), chosen at run time by
// bandKernels() when the CPU has AVX2. Only plain headers and templates over the lane
// types here (core/simd_lanes.hpp).
#include "probgrasp/core/simd_avx2_target.hpp"

#if PROBGRASP_SIMD_AVX2_TU
#include "band_blocks_kernel.hpp"

namespace probgrasp::fusion::detail {

BandKernels bandKernelsAvx2() { return {bandBoxesLanes<simd::Avx2>, bandChangesLanes<simd::Avx2>}; }

}  // namespace probgrasp::fusion::detail
#endif
