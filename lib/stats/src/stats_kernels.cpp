// The scalar and SSE2 instantiations of the lib/stats kernels and the run-time choice
// (core/cpu_dispatch; AVX2 in stats_kernels_avx2.cpp).
#include "stats_kernels.hpp"

#include "stats_kernels_lanes.hpp"

namespace probgrasp::stats::detail {

Kernels kernelsFor(SimdLevel level) {
#if PROBGRASP_SIMD_AVX2_TU
  if (level == SimdLevel::Avx2) return kernelsAvx2();
#endif
#if defined(__SSE2__)
  if (level != SimdLevel::Scalar) return laneKernels<simd::Sse2>();
#endif
  (void)level;
  return laneKernels<simd::Scalar>();
}

}  // namespace probgrasp::stats::detail
