// Compiled with -ffp-contract=off (lib/stats/CMakeLists.txt): the AVX2 and the baseline
// clones then round identically, so results are the same bytes on every x86-64 machine.
#include "montecarlo_kernel.hpp"

#include "probgrasp/fusion/probabilistic_update.hpp"

namespace probgrasp::stats::detail {
namespace {

template <typename Real>
inline void sweep(Real* __restrict mu, Real* __restrict tau, Real* __restrict v, Real* __restrict W,
                  const Real* __restrict tau0, const Real* __restrict v0, size_t n, const Real* t, const Real* s2,
                  int M, const int* trace_idx, int n_trace, Real* trace_out) {
  for (size_t c = 0; c < n; ++c) {
    const auto s = fusion::ProbabilisticState<Real>::prior(tau0[c], v0[c]);
    mu[c] = s.mu;
    tau[c] = s.tau_sq;
    v[c] = s.v;
    W[c] = s.W;
  }
  for (int i = 0; i < M; ++i) {
    const Real ti = t[i], si = s2[i];
    // Alg 2 on every cell; the local struct is scalar-replaced by the compiler.
    for (size_t c = 0; c < n; ++c) {
      fusion::ProbabilisticState<Real> s{mu[c], tau[c], v[c], W[c]};
      fusion::probabilisticUpdate(s, ti, si);
      mu[c] = s.mu;
      tau[c] = s.tau_sq;
      v[c] = s.v;
      W[c] = s.W;
    }
    if (trace_out) {
      for (int j = 0; j < n_trace; ++j) {
        trace_out[(static_cast<size_t>(j) * M + i) * 2 + 0] = mu[trace_idx[j]];
        trace_out[(static_cast<size_t>(j) * M + i) * 2 + 1] = tau[trace_idx[j]];
      }
    }
  }
}

}  // namespace

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define PROBGRASP_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define PROBGRASP_CLONES
#endif

PROBGRASP_CLONES
void fuseSweep(float* mu, float* tau, float* v, float* W, const float* tau0, const float* v0, size_t n, const float* t,
               const float* s2, int M, const int* trace_idx, int n_trace, float* trace_out) {
  sweep(mu, tau, v, W, tau0, v0, n, t, s2, M, trace_idx, n_trace, trace_out);
}

PROBGRASP_CLONES
void fuseSweep(double* mu, double* tau, double* v, double* W, const double* tau0, const double* v0, size_t n,
               const double* t, const double* s2, int M, const int* trace_idx, int n_trace, double* trace_out) {
  sweep(mu, tau, v, W, tau0, v0, n, t, s2, M, trace_idx, n_trace, trace_out);
}

}  // namespace probgrasp::stats::detail
