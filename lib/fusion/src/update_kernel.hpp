#pragma once
// The per-voxel measurement updates of the TSDF variants, as used by the voxel loop
// (tsdf_integrator.cpp): the scalar definition of each variant (Update<V>::apply) and a
// row kernel (Update<V>::applyRow) that updates the 8 voxels of a block row at once.
//
// The row kernels of proposed (Alg 2), sensor-model (eq 33-34) and traditional run 4 lanes
// at a time in SSE2 (the x86-64 baseline: no -march flag needed). Every lane performs the
// IEEE float operations of the scalar definition in the same order (no FMA: the default
// x86-64 target has none, so the scalar code is not contracted either), and the branches
// become lane selects, so the results are bit-identical to the scalar update
// (test_update_kernel_perf.cpp checks this on random and edge-case states). What it buys:
// the 3 divisions of an Alg 2 update are 3 `divps` for 4 voxels instead of 12 `divss` on one
// dependency chain each. The Bylow variants (exp weights, rarely the bottleneck) and
// non-SSE2 targets use the scalar definition lane by lane.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/probabilistic_update.hpp"
#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/fusion/weights.hpp"

namespace probgrasp::fusion::detail {

/// The inputs of one block row's 8 voxels: psi = z_measured - z_voxel [m] and the pixel's
/// normalized sensor variance (1 where unused), `use` = all bits set for a voxel that gets a
/// measurement (it projects onto a valid pixel, psi >= -xi and, where needed, sigma^2 > 0).
struct alignas(16) RowMeasurements {
  float psi[kBlockSide];
  float sigma_sq[kBlockSide];
  uint32_t use[kBlockSide];
};

/// Per-frame constants of the updates.
struct UpdateConstants {
  float inv_xi;  ///< 1 / truncation [1/m]
  float tau0;    ///< tau0^2 (proposed prior, normalized units)
  float v0;      ///< v0 (proposed prior)
};

template <Variant V>
struct Update;

// Applies the scalar definition to every used voxel of the row (the reference path).
template <typename U>
inline void applyRowScalar(float* const* ch, int base, const RowMeasurements& m, const UpdateConstants& k) {
  for (int x = 0; x < kBlockSide; ++x)
    if (m.use[x]) U::apply(ch, base + x, m.psi[x], k.inv_xi, m.sigma_sq[x], k.tau0, k.v0);
}

template <>
struct Update<Variant::Traditional> {
  static constexpr bool kNeedsSigma = false;
  // Every psi >= -xi fused with t clamped to 1, weight 1 (note 1): carves free space.
  static inline void apply(float* const* ch, int i, float psi, float inv_xi, float, float, float) {
    const float t = std::min(psi * inv_xi, 1.f);
    weightedAverageUpdate(ch[0][i], ch[1][i], t, 1.f);
  }
  static inline void applyRow(float* const* ch, int base, const RowMeasurements& m, const UpdateConstants& k);
};

// Band-limited variants: |psi| > xi is not fused; psi > xi marks a never-measured voxel
// known-free (mu = NaN, note 1) until a measurement with |t| <= 1 arrives.
template <Variant V>
struct BandUpdate {
  static inline void apply(float* const* ch, int i, float psi, float inv_xi, float sigma_sq, float tau0, float v0) {
    float& mu = ch[0][i];
    float& W = ch[1][i];
    const float t = psi * inv_xi;
    if (t > 1.f) {
      if (W == 0.f) mu = std::numeric_limits<float>::quiet_NaN();
      return;
    }
    if constexpr (V == Variant::Proposed) {
      if (std::isnan(mu)) {  // leaving the free mark: start from the prior
        mu = 0.f;
        W = 0.f;
        ch[2][i] = tau0;
        ch[3][i] = v0;
      }
      ProbabilisticState<float> s{mu, ch[2][i], ch[3][i], W};
      probabilisticUpdate(s, t, sigma_sq);
      mu = s.mu;
      ch[2][i] = s.tau_sq;
      ch[3][i] = s.v;
      W = s.W;
    } else if constexpr (V == Variant::SensorModel) {
      if (std::isnan(mu)) mu = 0.f, W = 0.f;
      inverseVarianceUpdate(mu, W, t, sigma_sq);
    } else {
      float w;
      if constexpr (V == Variant::BylowExp) w = bylowExpWeight(t);
      else if constexpr (V == Variant::BylowLin) w = bylowLinWeight(t);
      else w = bylowConstWeight(t);
      if (!(w > 0.f)) return;
      if (std::isnan(mu)) mu = 0.f, W = 0.f;
      weightedAverageUpdate(mu, W, t, w);
    }
    (void)tau0;
    (void)v0;
  }
  static inline void applyRow(float* const* ch, int base, const RowMeasurements& m, const UpdateConstants& k);
};

template <>
struct Update<Variant::Proposed> : BandUpdate<Variant::Proposed> {
  static constexpr bool kNeedsSigma = true;
};
template <>
struct Update<Variant::SensorModel> : BandUpdate<Variant::SensorModel> {
  static constexpr bool kNeedsSigma = true;
};
template <>
struct Update<Variant::BylowExp> : BandUpdate<Variant::BylowExp> {
  static constexpr bool kNeedsSigma = false;
};
template <>
struct Update<Variant::BylowLin> : BandUpdate<Variant::BylowLin> {
  static constexpr bool kNeedsSigma = false;
};
template <>
struct Update<Variant::BylowConst> : BandUpdate<Variant::BylowConst> {
  static constexpr bool kNeedsSigma = false;
};

#if defined(__SSE2__)
namespace sse {
inline __m128 select(__m128 mask, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b)); }
inline __m128 mask4(const uint32_t* use) { return _mm_castsi128_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(use))); }
/// std::max(a, 0) exactly: maxps returns its second operand unless the first is greater,
/// as std::max(a, b) = (a < b) ? b : a does (NaN and -0 included).
inline __m128 maxZero(__m128 a) { return _mm_max_ps(_mm_setzero_ps(), a); }

/// Whether 4 lanes of a band variant leave every voxel as it is: no lane is fused and every
/// lane to be marked free is free already (the voxels in front of the surface after the
/// first view), so the update is skipped, not computed and thrown away.
inline bool noChange(__m128 upd, __m128 mark_free, __m128 mu) {
  return _mm_movemask_ps(_mm_or_ps(upd, _mm_and_ps(mark_free, _mm_cmpord_ps(mu, mu)))) == 0;
}

/// 4 lanes of BandUpdate<Proposed>::apply: Alg 2 in the order of probabilisticUpdate.
inline void proposed4(float* mu_p, float* W_p, float* tau_p, float* v_p, __m128 use, __m128 t, __m128 s2,
                      const UpdateConstants& k) {
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.f), two = _mm_set1_ps(2.f);
  const __m128 nan = _mm_set1_ps(std::numeric_limits<float>::quiet_NaN());
  const __m128 mu = _mm_loadu_ps(mu_p), W = _mm_loadu_ps(W_p);
  const __m128 far = _mm_cmpgt_ps(t, one);
  const __m128 mark_free = _mm_and_ps(use, _mm_and_ps(far, _mm_cmpeq_ps(W, zero)));
  const __m128 upd = _mm_andnot_ps(far, use);
  if (noChange(upd, mark_free, mu)) return;
  const __m128 tau = _mm_loadu_ps(tau_p), v = _mm_loadu_ps(v_p);
  // leaving the free mark: start from the prior
  const __m128 was_free = _mm_cmpunord_ps(mu, mu);
  const __m128 m0 = _mm_andnot_ps(was_free, mu);
  const __m128 W0 = _mm_andnot_ps(was_free, W);
  const __m128 tau_0 = select(was_free, _mm_set1_ps(k.tau0), tau);
  const __m128 v_0 = select(was_free, _mm_set1_ps(k.v0), v);
  // probabilisticUpdate, operation by operation
  const __m128 tau_pos = maxZero(tau_0);
  const __m128 rho = _mm_div_ps(one, _mm_add_ps(s2, tau_pos));
  const __m128 W1 = _mm_add_ps(W0, rho);
  const __m128 alpha = _mm_div_ps(rho, W1);
  const __m128 mu1 = _mm_add_ps(_mm_mul_ps(alpha, t), _mm_mul_ps(_mm_sub_ps(one, alpha), m0));
  const __m128 t_star = _mm_sub_ps(t, mu1);
  const __m128 r = _mm_add_ps(tau_pos, s2);
  const __m128 rho_sq = _mm_mul_ps(r, r);
  const __m128 beta = _mm_div_ps(v_0, _mm_add_ps(_mm_mul_ps(two, rho_sq), v_0));
  const __m128 omb = _mm_sub_ps(one, beta);
  const __m128 tau1 = _mm_add_ps(_mm_mul_ps(beta, _mm_sub_ps(_mm_mul_ps(t_star, t_star), s2)), _mm_mul_ps(omb, tau_0));
  const __m128 rn = _mm_add_ps(maxZero(tau1), s2);
  const __m128 rn_sq = _mm_mul_ps(rn, rn);
  const __m128 v1 = _mm_add_ps(_mm_mul_ps(_mm_mul_ps(_mm_mul_ps(two, beta), beta), rn_sq), _mm_mul_ps(_mm_mul_ps(omb, omb), v_0));
  _mm_storeu_ps(mu_p, select(upd, mu1, select(mark_free, nan, mu)));
  _mm_storeu_ps(W_p, select(upd, W1, W));
  _mm_storeu_ps(tau_p, select(upd, tau1, tau));
  _mm_storeu_ps(v_p, select(upd, v1, v));
}

/// 4 lanes of BandUpdate<SensorModel>::apply (eq 33-34, inverseVarianceUpdate).
inline void sensorModel4(float* mu_p, float* W_p, __m128 use, __m128 t, __m128 s2) {
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.f);
  const __m128 nan = _mm_set1_ps(std::numeric_limits<float>::quiet_NaN());
  const __m128 mu = _mm_loadu_ps(mu_p), W = _mm_loadu_ps(W_p);
  const __m128 far = _mm_cmpgt_ps(t, one);
  const __m128 mark_free = _mm_and_ps(use, _mm_and_ps(far, _mm_cmpeq_ps(W, zero)));
  const __m128 upd = _mm_andnot_ps(far, use);
  if (noChange(upd, mark_free, mu)) return;
  const __m128 was_free = _mm_cmpunord_ps(mu, mu);
  const __m128 m0 = _mm_andnot_ps(was_free, mu);
  const __m128 W0 = _mm_andnot_ps(was_free, W);
  const __m128 w = _mm_div_ps(one, s2);
  const __m128 mu1 = _mm_div_ps(_mm_add_ps(_mm_mul_ps(W0, m0), _mm_mul_ps(w, t)), _mm_add_ps(W0, w));
  const __m128 W1 = _mm_add_ps(W0, w);
  _mm_storeu_ps(mu_p, select(upd, mu1, select(mark_free, nan, mu)));
  _mm_storeu_ps(W_p, select(upd, W1, W));
}

/// 4 lanes of Update<Traditional>::apply (weightedAverageUpdate with w = 1; 1 * t == t).
inline void traditional4(float* mu_p, float* W_p, __m128 use, __m128 psi, float inv_xi) {
  const __m128 one = _mm_set1_ps(1.f);
  // std::min(a, 1) = (1 < a) ? 1 : a; minps(a, 1) = (a < 1) ? a : 1: equal for every a
  const __m128 t = _mm_min_ps(_mm_mul_ps(psi, _mm_set1_ps(inv_xi)), one);
  const __m128 mu = _mm_loadu_ps(mu_p), W = _mm_loadu_ps(W_p);
  const __m128 mu1 = _mm_div_ps(_mm_add_ps(_mm_mul_ps(W, mu), t), _mm_add_ps(W, one));
  _mm_storeu_ps(mu_p, select(use, mu1, mu));
  _mm_storeu_ps(W_p, select(use, _mm_add_ps(W, one), W));
}
}  // namespace sse
#endif

inline void Update<Variant::Traditional>::applyRow(float* const* ch, int base, const RowMeasurements& m,
                                                   const UpdateConstants& k) {
#if defined(__SSE2__)
  for (int h = 0; h < kBlockSide; h += 4)
    sse::traditional4(ch[0] + base + h, ch[1] + base + h, sse::mask4(m.use + h), _mm_load_ps(m.psi + h), k.inv_xi);
#else
  applyRowScalar<Update<Variant::Traditional>>(ch, base, m, k);
#endif
}

template <Variant V>
inline void BandUpdate<V>::applyRow(float* const* ch, int base, const RowMeasurements& m, const UpdateConstants& k) {
#if defined(__SSE2__)
  if constexpr (V == Variant::Proposed || V == Variant::SensorModel) {
    const __m128 inv_xi = _mm_set1_ps(k.inv_xi);
    for (int h = 0; h < kBlockSide; h += 4) {
      const __m128 use = sse::mask4(m.use + h);
      const __m128 t = _mm_mul_ps(_mm_load_ps(m.psi + h), inv_xi);
      const __m128 s2 = _mm_load_ps(m.sigma_sq + h);
      const int i = base + h;
      if constexpr (V == Variant::Proposed)
        sse::proposed4(ch[0] + i, ch[1] + i, ch[2] + i, ch[3] + i, use, t, s2, k);
      else
        sse::sensorModel4(ch[0] + i, ch[1] + i, use, t, s2);
    }
    return;
  }
#endif
  applyRowScalar<Update<V>>(ch, base, m, k);
}

}  // namespace probgrasp::fusion::detail
