#pragma once
// The block box of the truncation band around each pixel of one depth-image row, for the
// touched-block search of the sparse volume (tsdf_integrator.cpp).
//
// Pixel (u, v) at depth z lies at g = z (A u + B_v) + C in block units; its band touches the
// blocks floor(g - xr) .. floor(g + xr) per axis (xr = xi / block length), clamped to the
// grid. bandBoxesLanes computes these boxes for a whole row, written once over a lane type
// of doubles (core/simd_lanes.hpp) and instantiated for scalar, SSE2 and AVX2
// (band_blocks.cpp, band_blocks_avx2.cpp): the same double operations in the same order on
// every path and exact floors, so the boxes are identical (test_update_kernel_perf.cpp).
#include <cstdint>

#include "probgrasp/core/cpu_dispatch.hpp"
#include "probgrasp/core/simd_lanes.hpp"

namespace probgrasp::fusion::detail {

struct BandRow {
  double A[3], B[3], C[3];  ///< g = z (A u + B) + C [blocks]
  double xr;                ///< truncation in blocks
  int hi_max[3];            ///< block dims - 1
};

/// Per pixel of a row: clamped box lo[a][u] .. hi[a][u] (empty, lo > hi, when the band
/// misses the grid on some axis). Meaningful only where the depth is > 0.
struct BandBoxOut {
  int32_t* lo[3];
  int32_t* hi[3];
};

/// Boxes of pixels [0, w) of a row.
using BandRowKernel = void (*)(const BandRow& r, const float* z, int w, const BandBoxOut& out);

namespace {

template <class L>
inline void bandBoxesLanes(const BandRow& r, const float* z, int w, const BandBoxOut& out) {
  auto boxes = [&](auto lane, int u) {
    using M = decltype(lane);
    const typename M::D uu = M::iotaD(u), zz = M::loadDFromFloat(z + u), xr = M::set1D(r.xr);
    for (int a = 0; a < 3; ++a) {
      const typename M::D g =
          M::addD(M::mulD(zz, M::addD(M::mulD(M::set1D(r.A[a]), uu), M::set1D(r.B[a]))), M::set1D(r.C[a]));
      M::storeInt32(out.lo[a] + u, M::maxD(M::floorD(M::subD(g, xr)), M::set1D(0.0)));
      M::storeInt32(out.hi[a] + u, M::minD(M::floorD(M::addD(g, xr)), M::set1D(double(r.hi_max[a]))));
    }
  };
  int u = 0;
  for (; u + L::WD <= w; u += L::WD) boxes(L{}, u);
  for (; u < w; ++u) boxes(simd::Scalar{}, u);
}

}  // namespace

/// The kernel of `level` (at most the CPU's: simdLevel() or lower).
BandRowKernel bandBoxesKernel(SimdLevel level);
#if PROBGRASP_SIMD_AVX2_TU
BandRowKernel bandBoxesKernelAvx2();
#endif

}  // namespace probgrasp::fusion::detail
