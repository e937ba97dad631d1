#pragma once
// Private to lib/stats: the kernels of stats_kernels.hpp written once over a lane type L
// (core/simd_lanes.hpp). Templates only, so every instantiation has the internal linkage of
// its lane type; the tails that do not fill a lane run the same template on simd::Scalar.
//
// The sweep is fusion::probabilisticUpdate itself on simd::Lanes<L, float / double>; the
// count tests the same inequality as a plain loop and sums 0/1 per lane (integers below
// 2^53, so exact in any order). No path fuses a multiply-add, hence every level gives the
// same bits (tests/stats/test_stats_kernels.cpp).
#include "probgrasp/core/simd_lanes.hpp"
#include "probgrasp/fusion/probabilistic_update.hpp"
#include "stats_kernels.hpp"

namespace probgrasp::stats::detail {
namespace {

/// Alg 2 with measurement (t, s2) on cells [begin, end) (end - begin a multiple of the width).
template <class L, typename Real>
inline void updateCells(Real* mu, Real* tau, Real* v, Real* W, size_t begin, size_t end, Real t, Real s2) {
  using A = simd::Precision<L, Real>;
  using V = simd::Lanes<L, Real>;
  const V tv(t), sv(s2);
  for (size_t c = begin; c < end; c += A::W) {
    fusion::ProbabilisticState<V> s{V::of(A::load(mu + c)), V::of(A::load(tau + c)), V::of(A::load(v + c)),
                                    V::of(A::load(W + c))};
    fusion::probabilisticUpdate(s, tv, sv);
    A::store(mu + c, s.mu.v);
    A::store(tau + c, s.tau_sq.v);
    A::store(v + c, s.v.v);
    A::store(W + c, s.W.v);
  }
}

template <class L, typename Real>
void sweepLanes(Real* mu, Real* tau, Real* v, Real* W, size_t n, const Real* t, const Real* s2, int M,
                const int* trace_idx, int n_trace, Real* trace_out) {
  const size_t full = n - n % static_cast<size_t>(simd::Precision<L, Real>::W);
  for (int i = 0; i < M; ++i) {
    updateCells<L>(mu, tau, v, W, 0, full, t[i], s2[i]);
    updateCells<simd::Scalar>(mu, tau, v, W, full, n, t[i], s2[i]);
    if (trace_out) {
      for (int j = 0; j < n_trace; ++j) {
        trace_out[(static_cast<size_t>(j) * M + i) * 2 + 0] = mu[trace_idx[j]];
        trace_out[(static_cast<size_t>(j) * M + i) * 2 + 1] = tau[trace_idx[j]];
      }
    }
  }
}

/// #{s in [begin, end): g_z > 0 and g_x^2 + g_y^2 <= tan^2(theta_f) g_z^2} (eq 102-106:
/// angle(g, z) <= theta_f for theta_f < 90 deg), end - begin a multiple of L::WD.
template <class L>
inline double insideCount(const double* x, const double* y2, const double* z, size_t begin, size_t end, double mx,
                          double mz, double tan_sq) {
  using D = typename L::D;
  const D vmx = L::set1D(mx), vmz = L::set1D(mz), vtan = L::set1D(tan_sq), zero = L::set1D(0.0), one = L::set1D(1.0);
  D acc = zero;
  for (size_t s = begin; s < end; s += L::WD) {
    const D gx = L::addD(vmx, L::loadD(x + s)), gz = L::addD(vmz, L::loadD(z + s));
    const D lhs = L::addD(L::mulD(gx, gx), L::loadD(y2 + s));
    const D inside = L::andD(L::cmpgtD(gz, zero), L::cmpleD(lhs, L::mulD(L::mulD(vtan, gz), gz)));
    acc = L::addD(acc, L::andD(inside, one));
  }
  return L::sumD(acc);
}

template <class L>
void countInsideLanes(const double* x, const double* y2, const double* z, size_t n, double sa, double ca,
                      const double* ratios, int nr, double tan_sq, double* counts) {
  const size_t full = n - n % static_cast<size_t>(L::WD);
  for (int j = 0; j < nr; ++j) {
    const double mx = ratios[j] * sa, mz = ratios[j] * ca;
    counts[j] += insideCount<L>(x, y2, z, 0, full, mx, mz, tan_sq) +
                 insideCount<simd::Scalar>(x, y2, z, full, n, mx, mz, tan_sq);
  }
}

template <class L>
Kernels laneKernels() {
  return {sweepLanes<L, float>, sweepLanes<L, double>, countInsideLanes<L>};
}

}  // namespace
}  // namespace probgrasp::stats::detail
