#pragma once
// Private to the voxel loop: projection, gather and update of a block's voxels, written
// once over a lane type L (core/simd_lanes.hpp) and instantiated for scalar, SSE2 (4 voxels
// per instruction) and AVX2 (a whole 8-voxel block row). Included by update_kernels.cpp
// and update_avx2.cpp; templates only, so every instantiation has the internal linkage of
// its lane type.
//
// The arithmetic of the updates is that of fusion/probabilistic_update.hpp itself
// (probabilisticUpdate, inverseVarianceUpdate, weightedAverageUpdate instantiated with
// simd::Lanes<L>); the branches of the scalar definition (update_kernel.hpp: Update<V>::apply)
// become lane selects. Every lane performs the IEEE float operations of the scalar
// definition in the same order (no FMA on any path), so every path gives the same bits
// (test_update_kernel_perf.cpp).
#include <limits>

#include "probgrasp/core/simd_lanes.hpp"
#include "probgrasp/fusion/probabilistic_update.hpp"
#include "update_lanes.hpp"

namespace probgrasp::fusion::detail {
namespace {

/// The measurements of L::W voxels: use mask, psi [m], sigma^2.
template <class L>
struct LaneMeasurements {
  typename L::F use, psi, s2;
};

/// The lane update of a variant with a lane kernel: voxels i .. i + L::W - 1 of ch.
template <LaneVariant V>
struct LaneUpdate {
  template <class L>
  static inline void run(float* const* ch, int i, const LaneMeasurements<L>& m, const UpdateConstants& k) {
    using F = typename L::F;
    const F use = m.use, psi = m.psi, s2 = m.s2;
    using R = simd::Lanes<L>;
    const F one = L::set1(1.f);
    const F mu = L::load(ch[0] + i), W = L::load(ch[1] + i);
    if constexpr (V == LaneVariant::Traditional) {
      (void)s2;
      // Every psi >= -xi fused with t = min(psi / xi, 1), weight 1 (note 1: carves). For the
      // finite psi here min(a, 1) as minps equals std::min(a, 1.f).
      const F t = L::min(L::mul(psi, L::set1(k.inv_xi)), one);
      R mu1 = R::of(mu), W1 = R::of(W);
      weightedAverageUpdate(mu1, W1, R::of(t), R(1.f));  // eq 27-28
      L::store(ch[0] + i, simd::select<L>(use, mu1.v, mu));
      L::store(ch[1] + i, simd::select<L>(use, W1.v, W));
    } else {
      // Band-limited: |t| > 1 is not fused; t > 1 marks a never-measured voxel known-free
      // (mu = NaN, note 1); a known-free voxel that gets a measurement restarts from the prior.
      const F t = L::mul(psi, L::set1(k.inv_xi));
      const F far = L::cmpgt(t, one);
      const F mark_free = L::and_(use, L::and_(far, L::cmpeq(W, L::set1(0.f))));
      const F upd = L::andnot(far, use);
      // Nothing fused and every voxel to be marked free is free already (the voxels in front
      // of the surface after the first view): skipped, not computed and thrown away.
      if (!L::any(L::or_(upd, L::and_(mark_free, L::isnum(mu))))) return;
      const F was_free = L::isnan(mu);
      const F m0 = L::andnot(was_free, mu), W0 = L::andnot(was_free, W);
      F mu1, W1;
      if constexpr (V == LaneVariant::Proposed) {
        const F tau = L::load(ch[2] + i), v = L::load(ch[3] + i);
        ProbabilisticState<R> s{R::of(m0), R::of(simd::select<L>(was_free, L::set1(k.tau0), tau)),
                                R::of(simd::select<L>(was_free, L::set1(k.v0), v)), R::of(W0)};
        probabilisticUpdate(s, R::of(t), R::of(s2));  // Alg 2
        L::store(ch[2] + i, simd::select<L>(upd, s.tau_sq.v, tau));
        L::store(ch[3] + i, simd::select<L>(upd, s.v.v, v));
        mu1 = s.mu.v, W1 = s.W.v;
      } else {
        R mu_r = R::of(m0), W_r = R::of(W0);
        inverseVarianceUpdate(mu_r, W_r, R::of(t), R::of(s2));  // eq 33-34
        mu1 = mu_r.v, W1 = W_r.v;
      }
      const F nan = L::set1(std::numeric_limits<float>::quiet_NaN());
      L::store(ch[0] + i, simd::select<L>(upd, mu1, simd::select<L>(mark_free, nan, mu)));
      L::store(ch[1] + i, simd::select<L>(upd, W1, W));
    }
  }
};

/// The 8 voxels of a block row from given measurements (the row kernel the tests compare).
template <class L, class Update>
inline void updateRowLanes(float* const* ch, int base, const RowMeasurements& m, const UpdateConstants& k) {
  for (int h = 0; h < kRowVoxels; h += L::W)
    Update::template run<L>(ch, base + h, {L::loadMask(m.use + h), L::load(m.psi + h), L::load(m.sigma_sq + h)}, k);
}

/// Every voxel of a block: projected onto the image (eq 23: the nearest pixel centre is the
/// floor of the coordinate + 0.5), its pixel's depth and sigma^2 gathered without branches
/// (a voxel off the image reads pixel 0 and is masked out), psi = z_measured - z_voxel
/// (eq 24, note 1: positive in front), then updated L::W voxels at a time. A voxel is used
/// when it is in front of the camera, projects into the image, the pixel has a depth,
/// psi >= -xi (else it is hidden behind the surface) and, with kNeedsSigma, sigma^2 > 0.
template <class L, bool kNeedsSigma, class Update>
inline void integrateBlockLanes(const FrameJob& f, const BlockJob& b) {
  using F = typename L::F;
  const F zero = L::set1(0.f), one = L::set1(1.f), half = L::set1(0.5f);
  const F width = L::set1(static_cast<float>(f.width)), height = L::set1(static_cast<float>(f.height));
  const F fx = L::set1(f.fx), fy = L::set1(f.fy), cx = L::set1(f.cx), cy = L::set1(f.cy);
  const F neg_xi = L::set1(-f.xi);
  const F dx0 = L::set1(f.dx[0]), dx1 = L::set1(f.dx[1]), dx2 = L::set1(f.dx[2]);
  for (int z = 0; z < kRowVoxels; ++z)
    for (int y = 0; y < kRowVoxels; ++y) {
      float row[3];
      for (int a = 0; a < 3; ++a)
        row[a] = (b.c0[a] + f.dy[a] * static_cast<float>(y)) + f.dz[a] * static_cast<float>(z);
      const int base = kRowVoxels * (y + kRowVoxels * z);
      for (int h = 0; h < kRowVoxels; h += L::W) {
        const F x = L::iota(h);
        const F px = L::add(L::set1(row[0]), L::mul(dx0, x));
        const F py = L::add(L::set1(row[1]), L::mul(dx1, x));
        const F pz = L::add(L::set1(row[2]), L::mul(dx2, x));
        const F inv_z = L::div(one, pz);
        const F uf = L::add(L::add(L::mul(L::mul(fx, px), inv_z), cx), half);
        const F vf = L::add(L::add(L::mul(L::mul(fy, py), inv_z), cy), half);
        const F in = L::and_(L::and_(L::cmpgt(pz, zero), L::and_(L::cmpge(uf, zero), L::cmpge(vf, zero))),
                             L::and_(L::cmplt(uf, width), L::cmplt(vf, height)));
        // truncation is the floor here: negative coordinates were masked to 0
        const F u0 = L::and_(in, uf), v0 = L::and_(in, vf);
        const F zm = L::gather(f.depth, u0, v0, f.width);
        const F psi = L::sub(zm, pz);
        F use = L::and_(in, L::and_(L::cmpgt(zm, zero), L::cmpnlt(psi, neg_xi)));
        if (!L::any(use)) continue;  // (before the second gather: rows behind the surface)
        F s2 = one;
        if constexpr (kNeedsSigma) {
          s2 = L::gather(f.sigma_sq, u0, v0, f.width);
          use = L::and_(use, L::cmpgt(s2, zero));
          if (!L::any(use)) continue;
        }
        Update::template run<L>(b.ch, base + h, {use, psi, s2}, f.k);
      }
    }
}

template <class L, LaneVariant V>
inline UpdateKernels laneKernels() {
  using U = LaneUpdate<V>;
  return {integrateBlockLanes<L, V != LaneVariant::Traditional, U>, updateRowLanes<L, U>};
}

}  // namespace
}  // namespace probgrasp::fusion::detail
