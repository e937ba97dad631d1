#pragma once
// The block box of the truncation band around each pixel of one depth-image row, for the
// touched-block search of the sparse volume (tsdf_integrator.cpp).
//
// Pixel (u, v) at depth z lies at g = z (A u + B_v) + C in block units; its band touches the
// blocks floor(g - xr) .. floor(g + xr) per axis (xr = xi / block length), clamped to the
// grid. bandBoxesRow computes these boxes for a whole row: 4 pixels per AVX instruction
// where the CPU has it (run-time dispatch; the build keeps the default x86-64 flags),
// otherwise one at a time. Both paths do the same double operations in the same order
// (target "avx" has no FMA) and floor exactly, so their boxes are identical
// (test_update_kernel_perf.cpp compares them).
#include <algorithm>
#include <cstdint>
#include <vector>

#if defined(__x86_64__) && defined(__GNUC__)
#define PROBGRASP_BAND_AVX 1
#include <immintrin.h>
#else
#define PROBGRASP_BAND_AVX 0
#endif

namespace probgrasp::fusion::detail {

struct BandRow {
  double A[3], B[3], C[3];  ///< g = z (A u + B) + C [blocks]
  double xr;                ///< truncation in blocks
  int hi_max[3];            ///< block dims - 1
};

/// Per pixel of a row: clamped box lo[a][u] .. hi[a][u] (empty, lo > hi, when the band
/// misses the grid on some axis). Meaningful only where the depth is > 0.
struct BandBoxes {
  std::vector<int32_t> lo[3], hi[3];
  void resize(int w) {
    for (auto& a : lo) a.resize(static_cast<size_t>(w));
    for (auto& a : hi) a.resize(static_cast<size_t>(w));
  }
};

inline int floorToInt(double x) {  // floor for |x| < 2^31
  const int i = static_cast<int>(x);
  return i - (x < i ? 1 : 0);
}

inline void bandBoxesScalar(const BandRow& r, const float* z, int u0, int u1, BandBoxes& out) {
  for (int u = u0; u < u1; ++u) {
    const double zz = z[u];
    for (int a = 0; a < 3; ++a) {
      const double g = zz * (r.A[a] * double(u) + r.B[a]) + r.C[a];
      out.lo[a][static_cast<size_t>(u)] = std::max(0, floorToInt(g - r.xr));
      out.hi[a][static_cast<size_t>(u)] = std::min(r.hi_max[a], floorToInt(g + r.xr));
    }
  }
}

#if PROBGRASP_BAND_AVX
inline bool bandHaveAvx() {
  static const bool yes = __builtin_cpu_supports("avx");  // CPU and OS (XSAVE) support
  return yes;
}

/// Pixels [0, n4) with n4 a multiple of 4; the clamps are done in double (exact integers
/// far inside the int range: |g| < 2^31 as for the scalar path) before the conversion.
__attribute__((target("avx"))) inline int bandBoxesAvx(const BandRow& r, const float* z, int w, BandBoxes& out) {
  const __m256d step = _mm256_set_pd(3.0, 2.0, 1.0, 0.0), xr = _mm256_set1_pd(r.xr), zero = _mm256_setzero_pd();
  int u = 0;
  for (; u + 4 <= w; u += 4) {
    const __m256d uu = _mm256_add_pd(_mm256_set1_pd(double(u)), step);  // exact integers
    const __m256d zz = _mm256_cvtps_pd(_mm_loadu_ps(z + u));
    for (int a = 0; a < 3; ++a) {
      const __m256d g = _mm256_add_pd(
          _mm256_mul_pd(zz, _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(r.A[a]), uu), _mm256_set1_pd(r.B[a]))),
          _mm256_set1_pd(r.C[a]));
      const __m256d lo = _mm256_max_pd(_mm256_floor_pd(_mm256_sub_pd(g, xr)), zero);
      const __m256d hi = _mm256_min_pd(_mm256_floor_pd(_mm256_add_pd(g, xr)), _mm256_set1_pd(double(r.hi_max[a])));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out.lo[a].data() + u), _mm256_cvttpd_epi32(lo));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out.hi[a].data() + u), _mm256_cvttpd_epi32(hi));
    }
  }
  return u;
}
#endif

/// Boxes of pixels [0, w) of a row (out must hold w entries per axis).
inline void bandBoxesRow(const BandRow& r, const float* z, int w, BandBoxes& out, bool allow_simd = true) {
  int u = 0;
#if PROBGRASP_BAND_AVX
  if (allow_simd && bandHaveAvx()) u = bandBoxesAvx(r, z, w, out);
#endif
  bandBoxesScalar(r, z, u, w, out);
  (void)allow_simd;
}

}  // namespace probgrasp::fusion::detail
