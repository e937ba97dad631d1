#pragma once
// The per-voxel measurement updates of the TSDF variants: the scalar definition of each
// variant (Update<V>::apply, branches as the notes state them), which is the reference the
// tests hold the vectorized voxel loop to, and the run-time choice of that loop's kernels
// (update_lanes_kernel.hpp: one body over a lane type for proposed, sensor-model and
// traditional; the Bylow variants, exp weights and rarely the bottleneck, apply this scalar
// definition per voxel after the vectorized projection and gather).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "probgrasp/core/cpu_dispatch.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/probabilistic_update.hpp"
#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/fusion/weights.hpp"
#include "update_lanes.hpp"

namespace probgrasp::fusion::detail {

static_assert(kRowVoxels == kBlockSide, "the row kernels update one block row");

/// One voxel's measurement: psi = z_measured - z_voxel [m] and the pixel's normalized
/// sensor variance (unused by the variants without a sensor model).
struct VoxelMeasurement {
  float psi;
  float sigma_sq;
};

template <Variant V>
struct Update;

template <>
struct Update<Variant::Traditional> {
  static constexpr bool kNeedsSigma = false;
  // Every psi >= -xi fused with t clamped to 1, weight 1 (note 1): carves free space.
  static inline void apply(float* const* ch, int i, const VoxelMeasurement& m, const UpdateConstants& k) {
    const float t = std::min(m.psi * k.inv_xi, 1.f);
    weightedAverageUpdate(ch[0][i], ch[1][i], t, 1.f);
  }
};

// Band-limited variants: |psi| > xi is not fused; psi > xi marks a never-measured voxel
// known-free (mu = NaN, note 1) until a measurement with |t| <= 1 arrives.
template <Variant V>
struct BandUpdate {
  static inline void apply(float* const* ch, int i, const VoxelMeasurement& m, const UpdateConstants& k) {
    float& mu = ch[0][i];
    float& W = ch[1][i];
    const float t = m.psi * k.inv_xi;
    const float sigma_sq = m.sigma_sq;
    if (t > 1.f) {
      if (W == 0.f) mu = std::numeric_limits<float>::quiet_NaN();
      return;
    }
    if constexpr (V == Variant::Proposed) {
      if (std::isnan(mu)) {  // leaving the free mark: start from the prior
        mu = 0.f;
        W = 0.f;
        ch[2][i] = k.tau0;
        ch[3][i] = k.v0;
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
      if constexpr (V == Variant::BylowExp)
        w = bylowExpWeight(t);
      else if constexpr (V == Variant::BylowLin)
        w = bylowLinWeight(t);
      else
        w = bylowConstWeight(t);
      if (!(w > 0.f)) return;
      if (std::isnan(mu)) mu = 0.f, W = 0.f;
      weightedAverageUpdate(mu, W, t, w);
    }
    (void)sigma_sq;
  }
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

/// The voxel-loop kernels of variant v for `level` (at most the CPU's: simdLevel() or lower).
UpdateKernels updateKernels(Variant v, SimdLevel level);

}  // namespace probgrasp::fusion::detail
