#pragma once
// The hot loop of the Monte Carlo search: one noisy sequence fused into every grid cell
// (structure of arrays, so the loop over cells vectorizes). Internal to lib/stats.
#include <cstddef>

namespace probgrasp::stats::detail {

/// Resets cell c to its prior (mu = 0, tau^2 = tau0[c], v = v0[c], W = 0), then fuses the
/// M measurements (t[i], s2[i]) with fusion::probabilisticUpdate into every cell
/// 0 <= c < n. When trace_out is given, after each step i the (mu, tau^2) of the cells
/// trace_idx[0..n_trace) are written to trace_out[(j * M + i) * 2 + {0, 1}].
void fuseSweep(float* mu, float* tau, float* v, float* W, const float* tau0, const float* v0, size_t n, const float* t,
               const float* s2, int M, const int* trace_idx, int n_trace, float* trace_out);
void fuseSweep(double* mu, double* tau, double* v, double* W, const double* tau0, const double* v0, size_t n,
               const double* t, const double* s2, int M, const int* trace_idx, int n_trace, double* trace_out);

}  // namespace probgrasp::stats::detail
