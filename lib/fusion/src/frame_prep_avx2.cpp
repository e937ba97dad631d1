// The frame-preparation kernels compiled for AVX2 (8 floats / 4 doubles per instruction),
// chosen at run time by framePrepKernels() when the CPU has AVX2; the rest of the project
// stays baseline x86-64. Only plain headers and templates over the lane types here (see
// core/simd_lanes.hpp).
#include "probgrasp/core/simd_avx2_target.hpp"

#if PROBGRASP_SIMD_AVX2_TU
#include "frame_prep_kernel.hpp"

namespace probgrasp::fusion::detail {

FramePrepKernels framePrepKernelsAvx2() { return {cosRow<simd::Avx2>, acosUnitBatch<simd::Avx2>}; }

}  // namespace probgrasp::fusion::detail
#endif
