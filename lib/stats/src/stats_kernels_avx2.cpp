// The lib/stats kernels compiled for AVX2 (8 floats / 4 doubles per instruction), chosen at
// run time by kernelsFor() when the CPU has AVX2. Only plain headers and templates over the
// lane types here (core/simd_lanes.hpp).
#include "probgrasp/core/simd_avx2_target.hpp"

#if PROBGRASP_SIMD_AVX2_TU
#include "stats_kernels_lanes.hpp"

namespace probgrasp::stats::detail {

Kernels kernelsAvx2() { return laneKernels<simd::Avx2>(); }

}  // namespace probgrasp::stats::detail
#endif
