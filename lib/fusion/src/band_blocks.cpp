// The band-box kernels for the baseline (SSE2, or scalar where the target has no SSE2) and
// the run-time choice among it and the AVX2 ones (band_blocks_avx2.cpp).
#include "band_blocks_kernel.hpp"

namespace probgrasp::fusion::detail {

BandKernels bandKernels(SimdLevel level) {
#if PROBGRASP_SIMD_AVX2_TU
  if (level == SimdLevel::Avx2) return bandKernelsAvx2();
#endif
#if defined(__SSE2__)
  if (level != SimdLevel::Scalar) return {bandBoxesLanes<simd::Sse2>, bandChangesLanes<simd::Sse2>};
#endif
  (void)level;
  return {bandBoxesLanes<simd::Scalar>, bandChangesLanes<simd::Scalar>};
}

}  // namespace probgrasp::fusion::detail
