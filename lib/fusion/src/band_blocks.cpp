// The band-box kernel for the baseline (SSE2, or scalar where the target has no SSE2) and
// the run-time choice among it and the AVX2 one (band_blocks_avx2.cpp).
#include "band_blocks_kernel.hpp"

namespace probgrasp::fusion::detail {

BandRowKernel bandBoxesKernel(SimdLevel level) {
#if PROBGRASP_SIMD_AVX2_TU
  if (level == SimdLevel::Avx2) return bandBoxesKernelAvx2();
#endif
#if defined(__SSE2__)
  if (level != SimdLevel::Scalar) return bandBoxesLanes<simd::Sse2>;
#endif
  (void)level;
  return bandBoxesLanes<simd::Scalar>;
}

}  // namespace probgrasp::fusion::detail
