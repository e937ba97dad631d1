#pragma once
// Private to lib/stats: the two hot loops (the Monte Carlo sweep of Alg 2 over the prior
// grid, the force-closure sample count of eq 102-106) behind plain function pointers, one
// instantiation per instruction set of stats_kernels_lanes.hpp (stats_kernels.cpp: scalar,
// SSE2 and the choice; stats_kernels_avx2.cpp: AVX2). Plain types only: this header is also
// compiled for AVX2.
#include <cstddef>

#include "probgrasp/core/cpu_dispatch.hpp"

namespace probgrasp::stats::detail {

/// Fuses the M measurements (t[i], s2[i]) with fusion::probabilisticUpdate into every cell
/// 0 <= c < n of the state arrays (mu, tau^2, v, W); after step i the (mu, tau^2) of the cells
/// trace_idx[0..n_trace) go to trace_out[(j * M + i) * 2 + {0, 1}] when trace_out is given.
template <typename Real>
using SweepKernel = void (*)(Real* mu, Real* tau, Real* v, Real* W, size_t n, const Real* t, const Real* s2, int M,
                             const int* trace_idx, int n_trace, Real* trace_out);

/// counts[j] += #{s in [0, n): angle(g_s, z) <= theta_f} with g_s = r_j (sin a, 0, cos a) + n_s
/// (x, y^2, z: the samples n_s, y stored squared; tan_sq = tan^2 theta_f).
using CountKernel = void (*)(const double* x, const double* y2, const double* z, size_t n, double sa, double ca,
                             const double* ratios, int nr, double tan_sq, double* counts);

struct Kernels {
  SweepKernel<float> sweep_float;
  SweepKernel<double> sweep_double;
  CountKernel count_inside;
};

/// The instantiations for `level` (core/cpu_dispatch: simdLevel()).
Kernels kernelsFor(SimdLevel level);
#if PROBGRASP_SIMD_AVX2_TU
Kernels kernelsAvx2();
#endif

}  // namespace probgrasp::stats::detail
