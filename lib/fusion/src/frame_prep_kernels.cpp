// The frame-preparation kernels for the baseline (SSE2, or scalar where the target has no
// SSE2) and the run-time choice among them and the AVX2 ones (frame_prep_avx2.cpp).
#include "frame_prep_kernel.hpp"

namespace probgrasp::fusion::detail {

FramePrepKernels framePrepKernels(SimdLevel level) {
#if PROBGRASP_SIMD_AVX2_TU
  if (level == SimdLevel::Avx2) return framePrepKernelsAvx2();
#endif
#if defined(__SSE2__)
  if (level != SimdLevel::Scalar) return {cosRow<simd::Sse2>, acosUnitBatch<simd::Sse2>};
#endif
  (void)level;
  return {cosRow<simd::Scalar>, acosUnitBatch<simd::Scalar>};
}

}  // namespace probgrasp::fusion::detail
