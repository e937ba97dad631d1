// The shading arithmetic for AVX2 (four double lanes per instruction), chosen at run time
// by renderer_shade.cpp through core/cpu_dispatch; the rest of the project stays baseline
// x86-64. Only plain headers and templates over the lane types here (core/simd_lanes.hpp).
#include "probgrasp/core/simd_avx2_target.hpp"

#if PROBGRASP_SIMD_AVX2_TU
#include "renderer_shade_kernel.hpp"

namespace probgrasp::geometry::detail {

void shadeLanesAvx2(const LaneFrame& f, const LaneInputs& in, int count, LaneOutputs& out) {
  shadeLanesKernel<simd::Avx2>(f, in, count, out);
}

}  // namespace probgrasp::geometry::detail
#endif
