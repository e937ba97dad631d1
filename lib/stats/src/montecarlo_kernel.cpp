// The Monte Carlo sweep: priors set here, the fused measurements by the lane kernels of
// stats_kernels_lanes.hpp on the instruction set core/cpu_dispatch picks (every level the
// same bits).
#include "montecarlo_kernel.hpp"

#include "probgrasp/fusion/probabilistic_update.hpp"
#include "stats_kernels.hpp"

namespace probgrasp::stats::detail {
namespace {

template <typename Real>
void resetToPrior(Real* mu, Real* tau, Real* v, Real* W, const Real* tau0, const Real* v0, size_t n) {
  for (size_t c = 0; c < n; ++c) {
    const auto s = fusion::ProbabilisticState<Real>::prior(tau0[c], v0[c]);
    mu[c] = s.mu;
    tau[c] = s.tau_sq;
    v[c] = s.v;
    W[c] = s.W;
  }
}

}  // namespace

void fuseSweep(float* mu, float* tau, float* v, float* W, const float* tau0, const float* v0, size_t n, const float* t,
               const float* s2, int M, const int* trace_idx, int n_trace, float* trace_out) {
  resetToPrior(mu, tau, v, W, tau0, v0, n);
  kernelsFor(simdLevel()).sweep_float(mu, tau, v, W, n, t, s2, M, trace_idx, n_trace, trace_out);
}

void fuseSweep(double* mu, double* tau, double* v, double* W, const double* tau0, const double* v0, size_t n,
               const double* t, const double* s2, int M, const int* trace_idx, int n_trace, double* trace_out) {
  resetToPrior(mu, tau, v, W, tau0, v0, n);
  kernelsFor(simdLevel()).sweep_double(mu, tau, v, W, n, t, s2, M, trace_idx, n_trace, trace_out);
}

}  // namespace probgrasp::stats::detail
