// The shading arithmetic for AVX2 (four lanes per instruction), chosen at run time by
// renderer_shade.cpp when the CPU has AVX2; the rest of the project stays baseline x86-64.
// Only plain headers here (renderer_lanes.hpp, immintrin.h): an inline function from a
// shared header compiled with AVX2 could be picked by the linker for the SSE2 code too.
#include "renderer_lanes.hpp"

#if PROBGRASP_RENDERER_AVX2
#pragma GCC target("avx2")
#include <immintrin.h>

namespace probgrasp::geometry::detail {
namespace {

struct Avx2 {
  using D = __m256d;
  static constexpr int W = 4;
  static D load(const double* p) { return _mm256_load_pd(p); }
  static D set1(double x) { return _mm256_set1_pd(x); }
  static D add(D a, D b) { return _mm256_add_pd(a, b); }
  static D sub(D a, D b) { return _mm256_sub_pd(a, b); }
  static D mul(D a, D b) { return _mm256_mul_pd(a, b); }
  static D div(D a, D b) { return _mm256_div_pd(a, b); }
  static D sqrt(D a) { return _mm256_sqrt_pd(a); }
  static D and_(D a, D b) { return _mm256_and_pd(a, b); }
  static D andnot(D a, D b) { return _mm256_andnot_pd(a, b); }
  static D or_(D a, D b) { return _mm256_or_pd(a, b); }
  static D xor_(D a, D b) { return _mm256_xor_pd(a, b); }
  static D cmpgt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
  static D cmpngt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_NGT_UQ); }
  static D cmplt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
  static void store(double* p, D a) { _mm256_store_pd(p, a); }
  static void storeFloats(float* p, D a) { _mm_store_ps(p, _mm256_cvtpd_ps(a)); }
};

#include "renderer_shade_kernel.hpp"

}  // namespace

void shadeLanesAvx2(const LaneFrame& f, const LaneInputs& in, int count, LaneOutputs& out) {
  shadeLanesKernel<Avx2>(f, in, count, out);
}

}  // namespace probgrasp::geometry::detail
#endif
