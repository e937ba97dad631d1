// The voxel-loop kernels for the baseline (SSE2, or scalar where the target has no SSE2),
// the Bylow variants' kernels (the scalar update per voxel after the lane projection), and
// the run-time choice among them and the AVX2 ones (update_avx2.cpp).
#include "update_kernel.hpp"
#include "update_lanes_kernel.hpp"

#include "probgrasp/core/error.hpp"

namespace probgrasp::fusion::detail {
namespace {

/// The scalar definition Update<V>::apply for each used voxel of the lanes.
template <Variant V>
struct ScalarUpdate {
  template <class L>
  static inline void run(float* const* ch, int i, const LaneMeasurements<L>& m, const UpdateConstants& k) {
    alignas(32) float p[L::W], s[L::W];
    alignas(32) uint32_t u[L::W];
    L::store(p, m.psi);
    L::store(s, m.s2);
    L::storeMask(u, m.use);
    for (int x = 0; x < L::W; ++x)
      if (u[x]) Update<V>::apply(ch, i + x, {p[x], s[x]}, k);
  }
};

template <class L, Variant V>
UpdateKernels scalarUpdateKernels() {
  using U = ScalarUpdate<V>;
  return {integrateBlockLanes<L, Update<V>::kNeedsSigma, U>, updateRowLanes<L, U>};
}

template <class L>
UpdateKernels kernelsFor(Variant v) {
  switch (v) {
    case Variant::Proposed:
      return laneKernels<L, LaneVariant::Proposed>();
    case Variant::SensorModel:
      return laneKernels<L, LaneVariant::SensorModel>();
    case Variant::Traditional:
      return laneKernels<L, LaneVariant::Traditional>();
    case Variant::BylowExp:
      return scalarUpdateKernels<L, Variant::BylowExp>();
    case Variant::BylowLin:
      return scalarUpdateKernels<L, Variant::BylowLin>();
    case Variant::BylowConst:
      return scalarUpdateKernels<L, Variant::BylowConst>();
    default:
      throwUsageError("FusionParams::variant", "not a TSDF variant");
  }
}

}  // namespace

UpdateKernels updateKernels(Variant v, SimdLevel level) {
#if PROBGRASP_SIMD_AVX2_TU
  if (level == SimdLevel::Avx2) {
    switch (v) {
      case Variant::Proposed:
        return updateKernelsAvx2(LaneVariant::Proposed);
      case Variant::SensorModel:
        return updateKernelsAvx2(LaneVariant::SensorModel);
      case Variant::Traditional:
        return updateKernelsAvx2(LaneVariant::Traditional);
      default:
        break;  // the Bylow variants: SSE2 projection, scalar updates
    }
  }
#endif
#if defined(__SSE2__)
  if (level != SimdLevel::Scalar) return kernelsFor<simd::Sse2>(v);
#endif
  (void)level;
  return kernelsFor<simd::Scalar>(v);
}

}  // namespace probgrasp::fusion::detail
